"""How the UCS of the calibrated quartz schist answers the platen-specimen
friction: peak stress and Young's modulus against the friction coefficient,
per specimen slenderness, angle and packing, each packing run at every
friction (paired). Shows where the specimen's ends lock, beyond which more
friction changes the test by no more than re-running it does, and so where a
measured friction can be sized and where it is bounded below only.

Usage: python benchmarks/platen_friction_response.py [--frictions 0 0.1 0.2 0.3 0.5 0.8]
       [--slenderness 2 1] [--angles 0 60] [--packings 0 1 2] [--resolution quick]
       [--csv results/quartz_schist/platen_friction_response.csv] [--figure PNG]
"""
from dataclasses import replace
from pathlib import Path

import numpy as np

from calibrated import (check_sweep, run_jobs, study_and_material, sweep_parser,
                        write_rows)


def _one(job):
    from dem_core.model import Model
    from pipeline.run.experiment import run
    resolution, friction, slenderness, angle, packing = job
    study, material = study_and_material(resolution)
    spec = replace(study.spec("ucs", angle, 0.0, packing), slenderness=slenderness)
    effects = {"platen_friction": {"friction": friction}} if friction > 0 else None
    rec, _ = run(spec, Model.of(material, effects))
    return dict(friction=friction, slenderness=slenderness, angle=angle, packing=packing,
                peak_mpa=rec["peak_stress_mpa"], modulus_gpa=rec["youngs_modulus_gpa"],
                steps=rec["steps"], wall_s=rec["wall_time_s"])


def summarise(rows, frictions):
    """Per (slenderness, angle): the packing mean and std of the peak at each
    friction, its rise over no friction [%], and the paired change from one
    friction to the next (mean and std over packings, % of the peak)."""
    out = []
    for s in sorted({r["slenderness"] for r in rows}, reverse=True):
        for a in sorted({r["angle"] for r in rows}):
            by = {(r["friction"], r["packing"]): r["peak_mpa"] for r in rows
                  if r["slenderness"] == s and r["angle"] == a}
            packings = sorted({p for _, p in by})
            peaks = np.array([[by[(f, p)] for p in packings] for f in frictions])
            step = 100 * np.diff(peaks, axis=0) / peaks[:-1]
            out.append(dict(slenderness=s, angle=a, mean=peaks.mean(1), std=peaks.std(1, ddof=1),
                            rise=100 * (peaks.mean(1) / peaks[0].mean() - 1),
                            step_mean=step.mean(1), step_std=step.std(1, ddof=1)))
    return out


def figure(rows, frictions, path):
    from pipeline.report.canvas import new_figure, save
    fig = new_figure(figsize=(9, 3.6))
    axes = fig.subplots(1, 2)
    for s, ls in ((2.0, "-"), (1.0, "--")):
        for a, colour in ((0.0, "C0"), (60.0, "C1"), (30.0, "C2"), (90.0, "C3")):
            these = [r for r in rows if r["slenderness"] == s and r["angle"] == a]
            if not these:
                continue
            for ax, key in zip(axes, ("peak_mpa", "modulus_gpa")):
                vals = np.array([[r[key] for r in these if r["friction"] == f]
                                 for f in frictions])
                ax.errorbar(frictions, vals.mean(1), vals.std(1, ddof=1), ls=ls, color=colour,
                            marker="o", ms=3, capsize=2,
                            label=f"{a:g} deg, height/width {s:g}")
    axes[0].set_ylabel("UCS peak stress [MPa]")
    axes[1].set_ylabel("Young's modulus [GPa]")
    for ax in axes:
        ax.set_xlabel("platen-specimen friction coefficient [1]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("Quartz schist (quick calibration): UCS against platen friction "
                 "(mean +- std over packings)", fontsize=9)
    fig.tight_layout()
    save(fig, path)


def main():
    ap = sweep_parser(__doc__, "platen_friction_response", [0, 1, 2],
                      frictions=[0.0, 0.1, 0.2, 0.3, 0.5, 0.8],
                      slenderness=[2.0, 1.0],
                      angles=[0.0, 60.0])
    args = ap.parse_args()
    if min(args.frictions) < 0 or max(args.frictions) > 1:
        ap.exit(2, "error: --frictions must lie in [0, 1]\n")
    check_sweep(ap, args)
    frictions = sorted(set(args.frictions))
    jobs = [(args.resolution, f, s, a, p) for s in args.slenderness for a in args.angles
            for p in args.packings for f in frictions]
    rows = run_jobs(_one, jobs, args.workers, lambda row: (
        f"friction {row['friction']:.2f} h/w {row['slenderness']:g} {row['angle']:4.0f} deg "
        f"packing {row['packing']}: peak {row['peak_mpa']:7.2f} MPa, E "
        f"{row['modulus_gpa']:6.2f} GPa, {row['steps']:7d} steps, {row['wall_s']:5.1f} s"))
    write_rows(rows, args.csv)
    print("\nUCS peak per friction: packing mean +- std [MPa] (rise over no friction [%]); "
          "then the paired change to the next friction, mean +- std over packings [%]")
    for s in summarise(rows, frictions):
        print(f"h/w {s['slenderness']:g}, {s['angle']:g} deg: " + "; ".join(
            f"{f:g}: {m:.1f} +- {d:.1f} ({r:+.0f})"
            for f, m, d, r in zip(frictions, s["mean"], s["std"], s["rise"])))
        print("    steps: " + "; ".join(
            f"{a:g}->{b:g}: {m:+.1f} +- {d:.1f}" for a, b, m, d in
            zip(frictions, frictions[1:], s["step_mean"], s["step_std"])))
    figure(rows, frictions, Path(args.figure))
    print(f"wrote {args.csv} and {args.figure}")


if __name__ == "__main__":
    main()
