"""The diagnosis loop's pictures and reports: where the model fails, the
ranking of candidate effects, and the error before and after an effect was
added."""
import math
from pathlib import Path

import numpy as np

from pipeline.calibrate.holdout import HOLDOUT_PACKINGS, drift_text
from pipeline.calibrate.saved import accepted_misfit_text
from pipeline.calibrate.stages import TOLERANCE
from pipeline.loop.compare import FAIL_Z
from pipeline.loop.ranking import SIZED_SHARE
from pipeline.report.canvas import new_figure, save
from pipeline.report.diagnosis_text import (TEST_LABELS, fitted_text, held_text,
                                            next_tests_lines, scatter_lines,
                                            screening_lines, sigma_text, sizes_text, test_text,
                                            unmeasured_lines, verdict_text)
from pipeline.report.improve_text import probes_text, profile_text, refined_text, rerun_text
from pipeline.spec.measurements import shape_text
from pipeline.spec.points import SLENDERNESS
from pipeline.spec.quantities import QUANTITIES


def _key(r):
    """A panel's: specimens of other than the standard slenderness get their own."""
    return ((r["test"] == "brazilian" and "brazilian_" or "") + r["quantity"]
            + shape_text(r.get("slenderness", SLENDERNESS)))


def _panel_title(sel):
    """``Brazilian tensile strength [MPa]``: the tests and the quantity of a panel."""
    tests = sorted({r["test"] for r in sel}, key=list(TEST_LABELS).index)
    return (" / ".join(TEST_LABELS[t] for t in tests)
            + shape_text(sel[0].get("slenderness", SLENDERNESS)) + " "
            + QUANTITIES[sel[0]["quantity"]].label + f" [{sel[0]['units']}]")


def error_limit(*row_sets):
    """The colour scale's half-range [relative]: the largest |error| of all the
    row sets, so that maps drawn with it (before and after) read alike."""
    return max([0.05] + [abs(r["rel_error"]) for rows in row_sets for r in rows
                         if np.isfinite(r["rel_error"])])


def where_it_fails_figure(rows, title="model - measurement", limit=None):
    """Per quantity, the relative error over angle x confinement (a row of
    angles for Brazilian and envelope quantities), failing cells crossed;
    ``limit`` fixes the colour scale (default: this figure's largest error)."""
    quantities = list(dict.fromkeys(_key(r) for r in rows))
    panels = []
    for q in quantities:
        sel = [r for r in rows if _key(r) == q]
        angles = sorted({r["angle_deg"] for r in sel})
        confs = sorted({r["confinement_mpa"] for r in sel
                        if not math.isnan(r["confinement_mpa"])}) or [math.nan]
        panels.append((sel, angles, confs))
    n_rows = max(len(c) for _, _, c in panels)
    n_cols = max(len(a) for _, a, _ in panels)
    # square cells: a one-row map is a strip, not a row stretched to full height
    fig = new_figure(figsize=(max(3.0, 0.45 * n_cols + 1.0) * len(panels) + 1.2,
                              0.45 * n_rows + 1.6), layout="constrained")
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    lim = limit if limit is not None else error_limit(rows)
    for ax, (sel, angles, confs) in zip(axes, panels):
        grid = np.full((len(confs), len(angles)), np.nan)
        # (row, column) of each point: its confinement (one row if none) and angle
        cells = [(0 if math.isnan(r["confinement_mpa"]) else confs.index(r["confinement_mpa"]),
                  angles.index(r["angle_deg"]), r) for r in sel]
        for c, a, r in cells:
            grid[c, a] = 100 * r["rel_error"]
        im = ax.imshow(grid, cmap="RdBu_r", vmin=-100 * lim, vmax=100 * lim, aspect="equal",
                       origin="lower")
        for c, a, r in cells:
            dark = abs(r["rel_error"]) > 0.6 * lim
            if r["fails"]:
                ax.plot(a, c, "x", color="0.85" if dark else "0.35", ms=16, mew=1.0)
            ax.text(a, c, f"{100 * r['rel_error']:+.0f}", ha="center", va="center", fontsize=7,
                    color="white" if dark else "black", fontweight="bold")
        ax.set_xticks(range(len(angles)), [f"{a:g}" for a in angles], fontsize=7)
        # a Brazilian or envelope quantity has one value per angle: no confinement axis
        ax.set_yticks([] if math.isnan(confs[0]) else range(len(confs)),
                      [] if math.isnan(confs[0]) else [f"{c:g}" for c in confs], fontsize=7)
        ax.set_xlabel("layering angle [deg]", fontsize=7)
        ax.set_ylabel("confinement [MPa]" if not math.isnan(confs[0]) else "", fontsize=7)
        ax.set_title(_panel_title(sel), fontsize=7)
    fig.colorbar(im, ax=list(axes), label="relative error [%]", fraction=0.04,
                 aspect=8 * max(1, n_rows))
    fig.suptitle(f"{title}: relative error [%], x = |z| > {FAIL_Z:g}", fontsize=8)
    return fig


def held_miss_lines(result):
    """The calibration's own lab rows that the calibrated model, on this
    diagnosis' packings, misses beyond the calibration's tolerance: the
    calibration fitted its targets (c and phi, not each triaxial peak) on
    its own packings, so a packing-sensitive value can miss here by more,
    and that part of the misfit is no missing effect."""
    missed = [p for p in result["points"] if p.get("source") == "calibration"
              and abs(p["rel_error"]) > TOLERANCE]
    if not missed:
        return []
    each = "; ".join(f"{test_text(p)}: {QUANTITIES[p['quantity']].label} "
                     f"{100 * p['rel_error']:+.1f} % (z {p['z']:+.1f})" for p in missed)
    hold = result.get("calibration_holdout")
    drift = (drift_text(hold) if hold else
             f"`calibrate --holdout {HOLDOUT_PACKINGS}` measures how far the calibrated model "
             "moves on packings it was not fitted on.")
    return [f"The calibrated model misses its own calibration rows on these packings by "
            f"more than the calibration's {100 * TOLERANCE:g} %: {each}. The calibration "
            "fitted its targets (c and phi, not each triaxial peak) on its own packings; "
            f"what other packings move is part of every misfit below. {drift}".rstrip()]


def _paragraph(lines):
    return lines + [""] if lines else []


def write_diagnosis_report(result, folder, measurements_name, study):
    """diagnosis/report.md with its figure and ranking.csv; returns the paths."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    fig = save(where_it_fails_figure(result["points"], title="calibrated model - measurement"),
               folder / "where_it_fails.png")
    cols = ("effect", "parameter", "score", "dof", "p_value", "implied_value", "implied_se",
            "explained_share", "aliasing", "verdict")
    table = folder / "ranking.csv"
    table.write_text("\n".join([",".join(cols)] + [",".join(
        f"{v:.4g}" if isinstance(v, float) else str(v) for v in (
            r["effect"], p["name"], r["score"], r["dof"], r["p_value"], p["implied_value"],
            p["implied_se"], r["explained_share"], r["aliasing"], r["verdict"]))
        for r in result["ranking"] for p in r["parameters"]]) + "\n")
    v = result["verdict"]
    failing = [p for p in result["points"] if p["fails"]]
    accepted = accepted_misfit_text(result.get("calibration_misfits_pct"), study.resolution)
    lines = [f"# Diagnosis of {study.name} against {measurements_name}", "",
             f"Model: {study.resolution} resolution, {study.packings} packing(s), "
             f"calibration knobs free: {', '.join(result['knobs'])}.",
             f"Compared: {len(result['points'])} measured points{held_text(result)}; "
             f"{len(failing)} fail (|z| > {FAIL_Z:g}).", *unmeasured_lines(result), "",
             *_paragraph([f"**WARNING** {accepted}."] if accepted else []),
             *_paragraph(held_miss_lines(result)),
             f"**Verdict: {verdict_text(v)}** (lack of fit after re-calibration: weighted "
             f"misfit {v['misfit']:.1f} on {v['dof']} degrees of freedom, "
             f"{sigma_text(v)}, p = {v['p_lack_of_fit']:.2g})",
             "", *screening_lines(result),
             "## Where the model fails", "", "![where it fails](where_it_fails.png)", "",
             "## Candidate effects, best first", "",
             "| effect | score (dof) | p | implied values +- s.e. | share explained "
             "| aliasing | verdict |", "|---|---|---|---|---|---|---|"]
    for r in result["ranking"]:
        lines.append(f"| {r['effect']} | {r['score']:.1f} ({r['dof']}) | "
                     f"{r['p_value']:.2g} | {sizes_text(r)} | "
                     f"{100 * r['explained_share']:.0f} % | {r['aliasing']:.2f} | "
                     f"{r['verdict']} |")
    lines += ["", "score: the misfit the effect's best sizes explain, a chi-square with one "
              "degree of freedom per parameter these data determine (the first, which "
              "switches the effect on, and each further one that adds significantly); "
              "candidates are ordered by its tail probability. s.e.: the standard error of "
              "each implied value with the knobs free, and r the correlation of two "
              "parameters' sizes; an effect whose s.e. is comparable to its range cannot be "
              "pinned down by these measurements, whatever its score. A further parameter "
              "that adds nothing significant is left out of the score, and is sized all the "
              f"same when its +- 2 s.e. spans at most {100 * SIZED_SHARE:g} % of its "
              "range.", "",
              *scatter_lines(result),
              *next_tests_lines(result.get("next_tests")),
              f"{result['runs_computed']} virtual tests run for this diagnosis, "
              f"{result['runs_cached']} taken from the task cache."]
    report = folder / "report.md"
    report.write_text("\n".join(lines) + "\n")
    return dict(report=str(report), figure=str(fig), table=str(table))


def error_fall_figure(before, after, effect):
    """Per quantity, the relative error over angle before and after the effect
    was added (one line per confinement)."""
    groups = {}
    for b, a in zip(before, after):
        groups.setdefault((b["test"], b["quantity"], b.get("slenderness", SLENDERNESS)),
                          []).append((b, a))
    fig = new_figure(figsize=(3.3 * len(groups), 3.2))
    axes = fig.subplots(1, len(groups), squeeze=False)
    for ax, ((test, q, shape), pairs) in zip(axes[0], groups.items()):
        for conf in sorted({b["confinement_mpa"] for b, _ in pairs}, key=str):
            sel = sorted([(b, a) for b, a in pairs if str(b["confinement_mpa"]) == str(conf)],
                         key=lambda ba: ba[0]["angle_deg"])
            x = [b["angle_deg"] for b, _ in sel]
            label = "" if math.isnan(conf) or test != "triaxial" else f", {conf:g} MPa"
            ax.plot(x, [100 * b["rel_error"] for b, _ in sel], "o--", color="tab:red",
                    label="before" + label, alpha=0.8)
            ax.plot(x, [100 * a["rel_error"] for _, a in sel], "s-", color="tab:blue",
                    label=f"with {effect}" + label)
        ax.axhline(0, color="k", lw=0.6)
        # the whole range of layering angles, also for a quantity measured at one
        ax.set_xlim(-5, 95)
        ax.set_xlabel("layering angle [deg]")
        ax.set_title(f"{TEST_LABELS[test]}{shape_text(shape)} {QUANTITIES[q].label} "
                     f"[{pairs[0][0]['units']}]",
                     fontsize=8)
    axes[0][0].set_ylabel("model - measured [%]")
    axes[0][0].legend(fontsize=6)
    fig.tight_layout()
    return fig


def write_improve_report(res, folder):
    """improve.csv, before/after maps, the error-fall figure, and a section
    "What was added" appended to the folder's report.md. Returns the paths."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    before = res["points_before"]
    after = [dict(p, rel_error=e, z=z, fails=abs(z) > FAIL_Z)
             for p, e, z in zip(before, res["rel_error_after"], res["z_after"])]
    effect = res["effect"]
    lim = error_limit(before, after)
    figs = [str(save(where_it_fails_figure(before, "before", lim), folder / "before.png")),
            str(save(where_it_fails_figure(after, f"after adding {effect}", lim),
                     folder / "after.png")),
            str(save(error_fall_figure(before, after, effect), folder / "error_fall.png"))]
    table = folder / "improve.csv"
    # the column only when a specimen is not standard: other tables stay as they were
    shaped = any(b.get("slenderness", SLENDERNESS) != SLENDERNESS for b in before)
    table.write_text("test,angle_deg,confinement_mpa," + "slenderness," * shaped
                     + "quantity,units,measured,"
                     "rel_error_before,rel_error_after,z_before,z_after\n" + "".join(
                         f"{b['test']},{b['angle_deg']:g},{b['confinement_mpa']:g},"
                         + ("," if b["test"] == "brazilian" else
                            f"{b.get('slenderness', SLENDERNESS):g},") * shaped
                         + f"{b['quantity']},{b['units']},{b['measured']:.6g},"
                         f"{b['rel_error']:.4f},{a['rel_error']:.4f},{b['z']:.3f},{a['z']:.3f}\n"
                         for b, a in zip(before, after)))
    if res.get("kept_start"):
        fitted = (f"{effect} switched on and fitted with the calibration knobs made no point "
                  "fit better than the model without it, which is kept "
                  "(" + ", ".join(f"{n} at its off-value {v:.3g}"
                                  for n, v in res["values"].items()) + ").")
    else:
        how = ("switched on at the size the scatter between specimens implies, the "
               "calibration knobs fitted to the means"
               if res["sized_by"] == "the scatter between specimens" else
               "switched on and fitted with the calibration knobs")
        fitted = (f"{effect} {how}: {fitted_text(res)} (standard errors); knobs "
                  + ", ".join(f"{k} x{v:.3g}" for k, v in res["knobs"].items()) + ".")
        if res.get("profile"):
            fitted += (f" {profile_text(res)}: where the weighted misfit, with the knobs "
                       "re-fitted (by re-runs where a probe's own run belies their linear "
                       "re-fit), has risen by 1 and by twice what re-running the same "
                       "packings scatters it (where it departs from +- 1 s.e., the response "
                       f"is not linear in the size). Re-runs: {probes_text(res['profile'])}.")
    rerun = rerun_text(res)
    searched = refined_text(res)
    lines = ["", f"## What was added: {effect}", "", fitted + (f" {searched}" if searched else ""),
             f"Weighted RMSE (root mean square of z): {res['weighted_rmse_before']:.2f} -> "
             f"{res['weighted_rmse_after']:.2f}; failing points "
             f"{sum(p['fails'] for p in before)} -> {sum(p['fails'] for p in after)} "
             f"({res['evaluations']} evaluations, {res['runs_computed']} virtual tests run, "
             f"{res['runs_cached']} from the task cache)."
             + (f" The {rerun} (the diagnosis' verdict above comes from the linearised "
                "signatures; this test re-ran the effect)." if rerun else "")
             + f" **The loop's answer: {res['answer']}.**",
             "", "![error fall](error_fall.png)", "", "![before](before.png) "
             "![after](after.png)", "",
             "| test | angle [deg] | confinement [MPa] | quantity | error before | error after |",
             "|---|---|---|---|---|---|"]
    for b, a in zip(before, after):
        conf = "-" if math.isnan(b["confinement_mpa"]) else f"{b['confinement_mpa']:g}"
        lines.append(f"| {b['test']}{shape_text(b.get('slenderness', SLENDERNESS))} | "
                     f"{b['angle_deg']:g} | {conf} | {b['quantity']} | "
                     f"{100 * b['rel_error']:+.1f} % | {100 * a['rel_error']:+.1f} % |")
    report = folder / "report.md"
    text = report.read_text() if report.is_file() else ""
    marker = "\n## What was added"
    if marker in text:          # a re-run of improve replaces its section
        text = text[:text.index(marker)]
    report.write_text(text.rstrip("\n") + "\n" + "\n".join(lines) + "\n")
    return dict(report=str(report), table=str(table), figures=figs)
