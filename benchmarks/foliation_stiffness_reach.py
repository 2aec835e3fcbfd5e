"""How far the foliation_stiffness effect can bend the calibrated quartz
schist's Young's modulus against the layering angle: E(angle) / E(0 deg) of
UCS tests over a grid of its parameters (each packing run at every grid point,
paired), beside a transversely isotropic solid's curve. Shows which shapes of
E(angle) the effect can reach at all, so that a diagnosis against such data is
read against the effect's reach and not only its statistics.

Two moduli per test: the reported one, E_t50 (40-60 % of the peak), and the
elastic one over 10-30 % of the peak, before the cracking that sets in earlier
where the foliation shears easily; with the cracks formed by half the peak.

Usage: python benchmarks/foliation_stiffness_reach.py [--anisotropy 1 2 4]
       [--shear 1 0.3 0.05] [--angles 0 15 30 45 60 75 90] [--packings 0 1]
       [--resolution quick] [--csv results/quartz_schist/foliation_stiffness_reach.csv]
       [--figure PNG]
"""
import math
from pathlib import Path

import numpy as np

from calibrated import (check_sweep, run_jobs, study_and_material, sweep_parser,
                        write_rows)

EFFECT = "foliation_stiffness"
ELASTIC_WINDOW = (0.1, 0.3)     # share of the peak
MODULI = {"modulus_gpa": "E_t50 (40-60 % of the peak, as reported)",
          "elastic_modulus_gpa": "elastic E (10-30 % of the peak)"}


def elastic_modulus(history):
    """Slope [Pa] of axial stress on the central gauge's axial strain over
    ELASTIC_WINDOW of the peak, on the pre-peak branch; nan with fewer than 3
    records there, as for E_t50."""
    # E_t50's own window rule, at other shares (properties.py is part of every
    # task's digest, so its public modulus does not take a window)
    from pipeline.run.properties import GAUGE_AXIAL, _window
    sel = _window(history, 0.0, *ELASTIC_WINDOW)
    if len(sel) < 3:
        return math.nan
    return float(np.polyfit(np.asarray(history[GAUGE_AXIAL])[sel],
                            np.asarray(history["axial_stress"])[sel], 1)[0])


def cracks_by_half_peak(history):
    """Cracks formed from the start of loading to the first record at half the peak."""
    s = np.asarray(history["axial_stress"])
    cracks = np.asarray(history["cracks"])
    return int(cracks[int(np.argmax(s >= 0.5 * s.max()))] - cracks[0])


def _one(job):
    from dem_core.model import Model
    from pipeline.run.experiment import run
    resolution, anisotropy, shear, angle, packing = job
    study, material = study_and_material(resolution)
    values = {"anisotropy_ratio": anisotropy, "shear_ratio": shear}
    rec, res = run(study.spec("ucs", angle, 0.0, packing), Model.of(material, {EFFECT: values}))
    return dict(anisotropy_ratio=anisotropy, shear_ratio=shear, angle=angle, packing=packing,
                modulus_gpa=rec["youngs_modulus_gpa"],
                elastic_modulus_gpa=elastic_modulus(res.history) / 1e9,
                cracks_by_half_peak=cracks_by_half_peak(res.history),
                peak_mpa=rec["peak_stress_mpa"], steps=rec["steps"], wall_s=rec["wall_time_s"])


def ratios(rows, modulus="modulus_gpa"):
    """{(anisotropy, shear): (angles, mean, std)} of E(angle) / E(0 deg) of the
    ``modulus`` column, each packing divided by its own 0 deg modulus (paired),
    over packings."""
    out = {}
    for key in sorted({(r["anisotropy_ratio"], r["shear_ratio"]) for r in rows}):
        by = {(r["angle"], r["packing"]): r[modulus] for r in rows
              if (r["anisotropy_ratio"], r["shear_ratio"]) == key}
        angles = sorted({a for a, _ in by})
        packings = sorted({p for _, p in by})
        rel = np.array([[by[(a, p)] / by[(angles[0], p)] for p in packings] for a in angles])
        out[key] = (np.array(angles), rel.mean(1), rel.std(1, ddof=1))
    return out


def theory(angles):
    """E(angle) / E(0) of the continuum proof's transversely isotropic solid
    (E along the foliation twice E across it, nu 0.25, the shear modulus on
    it 0.6 of Saint-Venant's)."""
    from pipeline.workflow.continuum import saint_venant_shear, ti_modulus
    e_n, nu = 1.0, 0.25
    e_p = 2.0 * e_n
    g = 0.6 * saint_venant_shear(e_n, e_p, nu)
    return np.array([ti_modulus(a, e_n, e_p, g, nu) for a in angles])


def mean_cracks(rows):
    """{(anisotropy, shear): cracks by half the peak at each angle, mean over packings}."""
    out = {}
    for r in sorted(rows, key=lambda r: r["angle"]):
        out.setdefault((r["anisotropy_ratio"], r["shear_ratio"]), {}).setdefault(
            r["angle"], []).append(r["cracks_by_half_peak"])
    return {key: [float(np.mean(v)) for v in by.values()] for key, by in sorted(out.items())}


def ti_form_miss(angles, modulus):
    """The largest relative miss, over ``angles`` [deg], of the closest curve
    of the form every transversely isotropic solid's 1 / E(angle) takes,
    a0 + a2 cos 2 angle + a4 cos 4 angle (Lekhnitskii), fitted to 1 / modulus
    by least squares: 0 for a curve a transversely isotropic solid can make."""
    b = np.radians(np.asarray(angles, float))
    x = np.column_stack([np.ones_like(b), np.cos(2 * b), np.cos(4 * b)])
    compliance = 1.0 / np.asarray(modulus, float)
    fit = x @ np.linalg.lstsq(x, compliance, rcond=None)[0]
    return float(np.max(np.abs(compliance / fit - 1.0)))


def figure(tables, path):
    """One panel per modulus in ``tables`` ({column: ratios table})."""
    from pipeline.report.canvas import new_figure, save
    fig = new_figure(figsize=(6.4 * len(tables), 4.4))
    axes = np.atleast_1d(fig.subplots(1, len(tables), sharey=True))
    fine = np.linspace(0.0, 90.0, 91)
    for ax, (column, table) in zip(axes, tables.items()):
        ax.plot(fine, theory(fine), "k-", lw=2, label="transversely isotropic solid "
                "(E_p = 2 E_n, G = 0.6 Saint-Venant)")
        for i, ((a, s), (angles, mean, std)) in enumerate(table.items()):
            miss = f", TI-form miss {100 * ti_form_miss(angles, mean):.0f} %" \
                if len(angles) > 3 else ""
            ax.errorbar(angles, mean, std, marker="o", ms=3, capsize=2, color=f"C{i % 10}",
                        ls="-" if s == 1.0 else "--",
                        label=f"anisotropy {a:g}, shear {s:g}{miss}")
        ax.set_xlabel("layering angle [deg]")
        ax.set_title(MODULI[column], fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
    axes[0].set_ylabel("E(angle) / E(0 deg) [1]")
    fig.suptitle(f"Quartz schist (quick calibration) with {EFFECT}: reach of E(angle) "
                 "(mean +- std over packings)", fontsize=9)
    fig.tight_layout()
    save(fig, path)


def main():
    ap = sweep_parser(__doc__, "foliation_stiffness_reach", [0, 1],
                      anisotropy=[1.0, 2.0, 4.0],
                      shear=[1.0, 0.3, 0.05],
                      angles=[0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0])
    args = ap.parse_args()
    from dem_core.effects import get
    for name, vals in (("anisotropy_ratio", args.anisotropy), ("shear_ratio", args.shear)):
        p = next(q for q in get(EFFECT).parameters if q.name == name)
        try:
            [p.check(v, f"--{name.split('_')[0]}") for v in vals]
        except ValueError as err:
            ap.exit(2, f"error: {err}\n")
    if 0.0 not in args.angles:
        ap.exit(2, "error: --angles must include 0 (the moduli are relative to 0 deg)\n")
    check_sweep(ap, args)
    jobs = [(args.resolution, a, s, angle, p) for a in args.anisotropy for s in args.shear
            for p in args.packings for angle in sorted(set(args.angles))]
    rows = run_jobs(_one, jobs, args.workers, lambda row: (
        f"anisotropy {row['anisotropy_ratio']:4.2f} shear {row['shear_ratio']:4.2f} "
        f"{row['angle']:4.0f} deg packing {row['packing']}: E {row['modulus_gpa']:6.2f} GPa, "
        f"peak {row['peak_mpa']:7.2f} MPa, {row['wall_s']:5.1f} s"))
    write_rows(rows, args.csv)
    tables = {column: ratios(rows, column) for column in MODULI}
    angles = next(iter(tables["modulus_gpa"].values()))[0]
    for column, table in tables.items():
        print(f"\n{MODULI[column]}: E(angle) / E(0 deg), mean +- std over packings, at " +
              ", ".join(f"{a:g}" for a in angles) + " deg")
        print("theory: " + ", ".join(f"{v:.3f}" for v in theory(angles)))
        for (a, s), (_, mean, std) in table.items():
            print(f"anisotropy {a:g}, shear {s:g}: " +
                  ", ".join(f"{m:.3f} +- {d:.3f}" for m, d in zip(mean, std)) +
                  (f"; misses the closest transversely isotropic form by "
                   f"{100 * ti_form_miss(angles, mean):.1f} %" if len(angles) > 3 else ""))
    print("\ncracks formed by half the peak, mean over packings, at the same angles")
    for (a, s), counts in mean_cracks(rows).items():
        print(f"anisotropy {a:g}, shear {s:g}: " + ", ".join(f"{n:.0f}" for n in counts))
    figure(tables, Path(args.figure))
    print(f"wrote {args.csv} and {args.figure}")


if __name__ == "__main__":
    main()
