"""The proof of the diagnosis loop (pipeline.workflow.proof) as a page: one
row per hidden effect, the null cases, the criteria and the totals."""
from pipeline.workflow.proof import (RANKED_FIRST, RECOVERED_WITHIN, RMSE_FALL, UNIFORM_P,
                                     UNIFORM_SEEDS)

# how a profile interval's edge was found (pipeline.loop.profile)
_END = {"rise": "", "range": " (range end)", "probed": " (or beyond)",
        "scatter": " (or beyond: re-run scatter)"}


def summary_markdown(result, design):
    """The proof as a page: one row per hidden effect, the null cases, totals."""
    met = result["criteria_met"]
    yes = {True: "yes", False: "**no**"}
    lines = [f"# Diagnosis proof on hidden-effect data: {design.name}", "",
             f"{result['resolution']} resolution, {result['packings']} packing(s), "
             f"{result['points']} measured points (tests {', '.join(design.tests)} at "
             f"{', '.join(f'{a:g}' for a in design.angles_deg)} deg"
             + "".join(f"; UCS on specimens of slenderness {s:g} too"
                       for s in result.get("slenderness", ()))
             + "), relative noise "
             f"{result['noise']:g}; every effect of the library is a candidate.", "",
             "Weighted RMSE: root mean square of z = (model - measured) / sigma, before "
             "(the calibrated model), after re-calibrating the knobs alone (linearised) "
             "and after improve (the top-ranked effect fitted with the knobs, re-run). "
             "Recovered: the fitted value +- its standard error with the knobs free, and "
             "its 68 % profile interval from re-runs (pipeline.loop.profile).", "",
             "The loop's answer: the verdict after improve re-ran the top-ranked effect, "
             "confirmed on packings none of the fit's runs had where it overrules the "
             "diagnosis (pipeline.loop.verdict.loop_answer).", "",
             "| hidden effect | value | ranked first | top | verdict | loop's answer | "
             "recovered | "
             "weighted RMSE before / knobs alone / after improve | fall | left out: verdict "
             "| loop tests (run now) | loop wall [s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in result["cases"]:
        rec = "-" if c["recovered_value"] is None else (
            f"{c['recovered_value']:.3g} +- {c['recovered_se']:.2g} "
            f"({100 * c['recovered_error']:.0f} % off)")
        prof = c.get("recovered_profile")
        if prof:
            (low, high), ends = prof["interval"], prof["edges"]
            rec += f"; profile {low:.3g}{_END[ends[0]]} to {high:.3g}{_END[ends[1]]}"
        lines.append(f"| {c['hidden']} | {c['parameter']} = {c['hidden_value']:g} | "
                     f"{yes[c['ranked_first']]} | {c['top']} | {c['verdict']} | "
                     f"{c['loop_answer']} | {rec} | "
                     f"{c['rmse_before']:.2f} / {c['rmse_recalibrated']:.2f} / "
                     f"{c['rmse_after']:.2f} | "
                     f"{100 * c['rmse_fall']:.0f} % | {c['left_out_verdict']} | "
                     f"{c['loop_tests']} ({c['loop_runs']}) | {c['loop_wall_s']:.0f} |")
    lines += ["", "No hidden effect: each noise seed measures its own packings, never seen "
              "by the model, with replicate specimens, and the model draws packings of its "
              "own for it (its knob and effect sensitivities stay on the design's). "
              "Calibrated, the lack-of-fit p-values are uniform over [0, 1].", "",
              "| no hidden effect | specimens' / model's packing seeds from | verdict | "
              "p (lack of fit) | "
              "p (scatter) | sigma dof | top candidate (p) |", "|---|---|---|---|---|---|---|"]
    for n in result["null"]:
        scatter = "-" if n.get("p_scatter") is None else f"{n['p_scatter']:.2g}"
        lines.append(f"| noise seed {n['seed']} | {n['packing_seed']} / "
                     f"{n['model_seed']} | {n['verdict']} | "
                     f"{n['p_lack_of_fit']:.2g} | {scatter} | {n['sigma_dof']:.0f} | "
                     f"{n['top']} ({n['top_p']:.2g}) |")

    def judged(ok, what=None):
        return yes[ok] if ok is not None else (what or "not run")

    lines += ["", "Criteria:",
              f"- hidden effect ranked first in {result['ranked_first']} of "
              f"{len(result['cases'])} (at least {RANKED_FIRST} of 5): "
              f"{judged(met['ranked_first'])}",
              f"- weighted RMSE falls by at least {100 * RMSE_FALL:.0f} % after improve: "
              f"{judged(met['rmse_fall'])}",
              f"- recovered value within {100 * RECOVERED_WITHIN:.0f} % of the hidden one: "
              f"{judged(met['recovered'])}",
              f"- no false alarm without a hidden effect: {judged(met['no_false_alarm'])}",
              *_inside(result["cases"]),
              f"- the null p-values uniform (Kolmogorov-Smirnov p "
              f"{result['null_uniformity']:.2g} > {UNIFORM_P:g}): "
              + judged(met["uniform_p"], f"not assessed with fewer than {UNIFORM_SEEDS} seeds"),
              f"- a left-out effect is not replaced by a wrong one named with confidence: "
              f"{judged(met['left_out'])}", "",
              f"{result['runs']} virtual tests run in all, {result['wall_time_s'] / 60:.1f} min."]
    return "\n".join(lines) + "\n"


def _inside(cases):
    """How often the profile interval holds the hidden value (not a criterion:
    a 68 % interval misses it one time in three)."""
    judged = [c for c in cases if c.get("hidden_in_interval") is not None]
    return [f"- (for information) the hidden value inside the recovered 68 % profile "
            f"interval in {sum(c['hidden_in_interval'] for c in judged)} of {len(judged)}"
            ] if judged else []
