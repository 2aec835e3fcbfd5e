"""The diagnosis' numbers as text: sizes with their errors, the sigmas' test,
the scatter between specimens and the tests to measure next, for the reports
and the command line."""
import math

from dem_core.effects import get
from pipeline.calibrate.saved import accepted_misfit_text
from pipeline.loop.screen import DISAGREE_Z
from pipeline.spec.measurements import shape_text
from pipeline.spec.points import SLENDERNESS

TEST_LABELS = {"ucs": "UCS", "triaxial": "triaxial", "brazilian": "Brazilian",
               "envelope": "envelope"}


def held_text(result):
    n = sum(p.get("source") == "calibration" for p in result["points"])
    return (f", {n} of them the calibration's own lab rows, which hold the knobs where "
            "the measurements do not measure those points") if n else ""


def unmeasured_lines(result):
    """The measured points left out because the model gave no value there."""
    lost = result.get("unmeasured") or []
    if not lost:
        return []
    return [f"left out, a model variant gave no value there: {', '.join(lost)}"]


def verdict_text(verdict):
    """The overall verdict, with the candidate that passed its own test where
    the lack of fit left it undecided."""
    if not verdict.get("leading"):
        return verdict["verdict"]
    return (f"{verdict['verdict']}; {verdict['leading']} is significant on its own "
            f"(p {verdict['leading_p']:.2g}): undecided, measure next")


def sigma_text(verdict):
    """How the lack-of-fit test treats its sigmas."""
    dof = verdict.get("sigma_dof", math.inf)
    if math.isinf(dof):
        return "sigmas known: chi-square"
    return (f"sigmas estimated from the scatter of packings and specimens on about "
            f"{dof:.0f} degrees of freedom: null distribution by simulation")


def test_text(t):
    """``triaxial at 45 deg, 8 MPa``; ``UCS (H/W 1) at 30 deg``."""
    where = f"{t['angle_deg']:g} deg"
    if t["test"] == "triaxial":
        where += f", {t['confinement_mpa']:g} MPa"
    return (f"{TEST_LABELS[t['test']]}{shape_text(t.get('slenderness', SLENDERNESS))} "
            f"at {where}")


def plan_text(t):
    """A plan's candidate in words: a new test point, more specimens at a
    measured one, or the model on more packings."""
    kind = t.get("kind", "new")
    if kind == "packings":
        return f"the model on {t['packings']} packings per point (a run, no lab test)"
    if kind == "specimens":
        return f"{t['specimens']} more specimens, {test_text(t)}"
    return test_text(t)


def scatter_lines(result):
    """The report's section on the scatter between replicate specimens."""
    v = result["verdict"]
    if v.get("p_scatter") is None:
        return []
    lines = ["## Scatter between specimens", "",
             "The replicate specimens' scatter against the model's between packings plus "
             "the specimens' own measurement error (relative stds); a two-sided F test per "
             f"quantity, combined p = {v['p_scatter']:.2g}. The means and the scatter are "
             "each tested at half the level, so that together they alarm at it.", "",
             "| quantity | specimens | packings | measurement | ratio of variances | "
             "the specimens scatter | p |", "|---|---|---|---|---|---|---|"]
    for name, q in v["scatter"].items():
        lines.append(f"| {name} | {100 * math.sqrt(q['specimen_rel_var']):.1f} % | "
                     f"{100 * math.sqrt(q['packing_rel_var']):.1f} % | "
                     f"{100 * math.sqrt(q['measurement_rel_var']):.1f} % | "
                     f"{q['ratio']:.2f} | {q['direction']} than the model's | "
                     f"{q['p_value']:.2g} |")
    # a candidate whose trial does not move the scatter has no size for it
    sized = [r for r in result["ranking"] if math.isfinite(r.get("scatter_value", math.nan))
             and math.isfinite(r.get("scatter_se", math.nan))]
    if sized:
        lines += ["", "Sizes that would explain the excess, from each candidate's trial: "
                  + "; ".join(f"{r['effect']} {r['parameters'][0]['name']} = "
                              f"{r['scatter_value']:.3g} +- {r['scatter_se']:.2g}"
                              for r in sized)]
    return lines + [""]


def next_tests_lines(plan):
    """The report's section on what to measure next."""
    if not plan or not plan.get("criterion"):
        return []
    if not plan["tests"]:
        return ["## What to measure next", "", nothing_to_add_text(plan), ""]
    lines = ["## What to measure next", "",
             f"Ranked to {plan['criterion']}, "
             + ("from sensitivities run at each candidate test (one packing)"
                if plan.get("sensitivities") == "computed" else
                "from the sensitivities this diagnosis measured, interpolated in angle and, "
                "for peak stresses, along the Mohr-Coulomb envelope (`--plan-runs` runs "
                "them at each candidate instead)")
             + "; a new test is assumed measured like the others, more specimens at a "
             "measured point as its own were." + model_share_text(plan), "",
             "| what to add | quantities | s.e. of the size it sharpens, before -> after | "
             "separation of the two leading candidates (chi-square) | lack of fit it adds "
             "if the leading one is real (chi-square) |", "|---|---|---|---|---|"]
    for t in plan["tests"]:
        lines.append(f"| {plan_text(t)} | {', '.join(t['quantities'])} | {t['parameter']}: "
                     f"{t['se_before']:.3g} -> {t['se_after']:.3g} | "
                     f"{t['separation']:.1f} | {t['lack_of_fit_rise']:.1f} |")
    return lines + [""]


def model_share_text(plan):
    """How much of the residuals' variance is the model's packing scatter
    (" ..." with a leading space; empty for a plan without it)."""
    if "model_share" not in plan:
        return ""
    return (f" The model's packing scatter is {100 * plan['model_share']:.0f} % of the "
            "residuals' variance at the measured points: more packings narrow that part, "
            "more specimens the rest.")


def nothing_to_add_text(plan):
    """Why a plan recommends no test."""
    n = plan["offered"]
    weighed = (f"{n} test point{'s' * (n != 1)} not yet measured (test x angle x "
               "confinement, on the grid and beyond it)")
    if "repeated" in plan:
        k = plan["repeated"]
        weighed += (f", {k} measured point{'s' * (k != 1)} with more specimens and the "
                    "model on twice its packings")
    return (f"Nothing to add would {plan['criterion']}: of the {weighed}, none adds a "
            "tenth of a chi-square or shrinks a standard error by 0.1 %." + model_share_text(plan))


def sizes_text(row):
    """An effect's implied values with their standard errors (and the
    correlation of two), e.g. "strength_ratio = 0.41 +- 0.05, joint_friction
    = 0.9 +- 0.3 (r -0.42)"; a parameter the score leaves out is said to be
    sized or not determined (it has its joint-fit value), and
    so is a size the effect cannot take (a linear extrapolation past its
    parameter's range)."""
    params = row["parameters"]
    ranges = {q.name: (q.lo, q.hi) for q in get(row["effect"]).parameters}
    parts = [f"{p['name']}: no size from these data" if not math.isfinite(p["implied_se"])
             else _value(p["name"], p["implied_value"], p["implied_se"])
             + _outside(p["implied_value"], *ranges[p["name"]])
             + _undetermined(p, params[0]["name"])
             for p in params]
    return _values(parts, [p["implied_se"] for p in params],
                   row.get("correlation") or [[1.0]])


def _undetermined(p, first):
    """What a parameter the score leaves out is: pinned down all the same, or
    not determined."""
    if p.get("determined", True):
        return ""
    if p.get("sized"):
        return f" (sized, not scored: it adds nothing significant beside {first})"
    return " (not determined by these data)"


def fitted_text(res):
    """improve's fitted values with their standard errors (and correlation)."""
    names = list(res["values"])
    return _values([_value(n, res["values"][n], res["value_se"][n]) for n in names],
                   [res["value_se"][n] for n in names], res["correlation"])


def _outside(value, lo, hi):
    # judged on the value as printed: 1.0004 on a range ending at 1 reads as 1
    return "" if lo <= float(f"{value:.3g}") <= hi else f" (outside its range {lo:g}-{hi:g})"


def _value(name, value, se):
    return f"{name} = {value:.3g} +- {se:.2g}"


def _values(parts, ses, corr):
    """The parts joined, with the correlation of two sized parameters."""
    text = ", ".join(parts)
    if len(ses) == 2 and all(math.isfinite(e) for e in ses):
        text += f" (r {corr[0][1]:+.2f})"
    return text


def screening_summary(s):
    """What a coarse screening found, whether it held, and the warnings it
    carries (the command line's lines and the report's opening)."""
    d = s["disagreement"]
    held = ("the ranking held" if s["order_held"] else
            "the leading candidate held, the order below it did not" if s["top_held"] else
            "the ranking did NOT hold: the leading candidate changed")
    lines = [f"screened at '{s['resolution']}' resolution: "
             f"{', '.join(s['coarse_ranking'][:s['keep']])} led ({s['coarse_verdict']}); "
             f"confirmed at the study's resolution: {held}"]
    if d["agree"] is None:
        lines.append(f"WARNING no measured point could be compared between the "
                     f"'{s['resolution']}' model and the study's, so whether they agree is "
                     "unknown: a ranking at the coarse resolution need not carry over")
    elif not d["agree"]:
        lines.append(f"WARNING the '{s['resolution']}' model and the study's disagree at "
                     f"{d['beyond']} of {d['compared']} measured points by more than "
                     f"{DISAGREE_Z:g} sigma (RMS {d['rms_z']:.1f} sigma), each on its own "
                     "calibration: a ranking at the coarse resolution need not carry over")
    if s.get("calibration_misfits_pct"):
        lines.append("WARNING " + accepted_misfit_text(s["calibration_misfits_pct"],
                                                       s["resolution"]))
    return lines


def screening_lines(result):
    """The report's section on a coarse screening: its summary, its ranking
    and the points where the two resolutions' models differ most."""
    s = result.get("screening")
    if not s:
        return []
    lines = ["## Coarse screening", "", *(f"- {t}" for t in screening_summary(s)), "",
             f"Ranking at '{s['resolution']}' (all candidates): "
             f"{', '.join(s['coarse_ranking'])}; {s['coarse_runs']} virtual tests there. "
             "The candidates below are the leading ones, diagnosed again at the study's "
             "resolution.", "",
             "| point | quantity | coarse model | study's model | difference | in sigma |",
             "|---|---|---|---|---|---|"]
    worst = sorted(s["disagreement"]["points"], key=lambda p: -abs(p["z"])
                   if math.isfinite(p["z"]) else 0.0)
    for p in worst[:8]:
        lines.append(f"| {test_text(p)} | {p['quantity']} | {p['coarse']:.4g} | "
                     f"{p['fine']:.4g} | {100 * p['rel']:+.1f} % | {p['z']:+.1f} |")
    return lines + [""]
