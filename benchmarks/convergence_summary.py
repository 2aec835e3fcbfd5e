"""The convergence benchmark's summary of its tests (means and packing stds per
resolution and angle, the targets and checks) and its figure."""
import numpy as np


def _stats(rows, part, test):
    out = {}
    for r in rows:
        # a disc that broke at a platen is no Brazilian test (ISRM), as in the study
        if r["part"] == part and r["test"] == test and not r.get("platen_failure"):
            out.setdefault(r["resolution"], {}).setdefault(f"{r['angle']:g}", []).append(
                r["value"])
    return {res: {a: [float(np.mean(v)), float(np.std(v, ddof=1)) if len(v) > 1 else 0.0]
                  for a, v in by.items()} for res, by in out.items()}


def summarise(rows, calibration, interface_bonds=None, fracture_energy=None):
    e = _stats(rows, "elastic", "ucs")
    ucs_mpa = _stats(rows, "strength", "ucs")
    material = f"quartz schist, {calibration}-resolution calibration"
    if interface_bonds:
        material += f", the bonds across the band boundary with {interface_bonds}'s strengths"
    if fracture_energy is not None:
        material += f", every bond's fracture energy {fracture_energy:g} J/m2"
    out = dict(material=material,
               e90_over_e0={r: v["90"][0] / v["0"][0] for r, v in e.items()
                            if "0" in v and "90" in v},
               e_gpa=e, ucs_mpa=ucs_mpa, brazilian_mpa=_stats(rows, "strength", "brazilian"),
               mean_radius_mm={r["resolution"]: r["mean_radius_mm"] for r in rows},
               brazilian_platen_failures=sum(bool(r.get("platen_failure")) for r in rows))
    ratio, targets = out["e90_over_e0"], {}
    if {"paper", "fine"} <= set(ratio):
        targets["e90_over_e0 paper vs fine within 5 %"] = abs(
            ratio["fine"] / ratio["paper"] - 1) <= 0.05
    if {"paper", "quick"} <= set(ratio):
        targets["e90_over_e0 quick within 10 % of paper"] = abs(
            ratio["quick"] / ratio["paper"] - 1) <= 0.10
    targets.update(_paper_vs_fine(ucs_mpa, "UCS"))
    out["targets"] = targets
    # what a calibration on sigma_t rests on
    out["checks"] = _paper_vs_fine(out["brazilian_mpa"], "Brazilian")
    return out


def _paper_vs_fine(stats, name):
    """{label: met} for each angle both resolutions ran: are the packing means
    of paper and fine within one packing std of each other?"""
    if not {"paper", "fine"} <= set(stats):
        return {}
    return {f"{name} {a} deg paper vs fine within one packing std":
            abs(stats["fine"][a][0] - m) <= max(s, stats["fine"][a][1])
            for a, (m, s) in stats["paper"].items() if a in stats["fine"]}


def figure(summary):
    from pipeline.report.canvas import new_figure
    radius = summary["mean_radius_mm"]
    # only the parts that were run
    panels = [p for p in (("e_gpa", "Young's modulus [GPa]", ("0", "90")),
                          ("ucs_mpa", "UCS [MPa]", ("0", "45", "90")),
                          ("brazilian_mpa", "Brazilian tensile strength [MPa]",
                           ("0", "45", "90"))) if summary[p[0]]]
    if summary["e90_over_e0"]:
        panels.append(None)
    fig = new_figure(figsize=(max(9, 3 * len(panels)), 4), layout="constrained")
    for ax, panel in zip(np.atleast_1d(fig.subplots(1, len(panels))), panels):
        if panel is None:
            ratio = summary["e90_over_e0"]
            names = sorted(ratio, key=lambda n: -radius[n])
            ax.plot([radius[n] for n in names], [ratio[n] for n in names], "o-k")
            ax.set_ylabel("E(90) / E(0)")
        else:
            key, label, angles = panel
            for a in angles:
                pts = sorted(((radius[n], *v[a]) for n, v in summary[key].items() if a in v),
                             reverse=True)
                if pts:
                    x, m, s = np.array(pts).T
                    ax.errorbar(x, m, yerr=s, marker="o", capsize=3, label=f"{a} deg")
            ax.set_ylabel(label)
            ax.legend(title="layering", fontsize=8)
        ax.set_xscale("log")
        ax.invert_xaxis()
        ax.minorticks_off()
        ax.set_xticks(list(radius.values()),
                      labels=[f"{n}\n{r:.2g}" for n, r in radius.items()])
        ax.set_xlabel("mean disc radius [mm]")
    fig.suptitle(f"Convergence with particle size, finer to the right (bars: std over "
                 f"packings)\n{summary['material']}", fontsize=10)
    return fig
