"""The diagnosis loop proven on measurements whose answer is known.

Each effect of the library is hidden in turn at the middle of its first
parameter's range; the synthesized measurements (with noise) are diagnosed
over the whole library, improved with the top-ranked effect, and diagnosed
again with the hidden effect left out of the candidates. Measurements with no
hidden effect are made as a lab makes them: replicate specimens, on packings
the model has never seen, a new set for each of many noise seeds, and the
model redraws its own packings for each (repeated experiments, both sides
drawn anew). Their lack-of-fit p-values must be uniform over [0, 1] (a
Kolmogorov-Smirnov test) and none below the diagnosis' level. The criteria
are the diagnosis loop's targets: the hidden effect ranks first in every
case, improve lowers the weighted RMSE by at least half and recovers
the hidden value within 25 %. The synthesized sets are a rock of their own,
so the calibration's lab rows (of the real rock) do not join them.
"""
from dataclasses import replace
import math
from pathlib import Path
import time

from dem_core.effects import EFFECTS, get
from scipy import stats

from pipeline.calibrate.saved import ensure_calibrated
from pipeline.loop.diagnose import diagnose
from pipeline.loop.improve import improve
from pipeline.report.diagnosis import write_diagnosis_report, write_improve_report
from pipeline.report.diagnosis_text import fitted_text, verdict_text
from pipeline.spec.measurements import load_measurements
from pipeline.spec.points import Point
from pipeline.workflow.synthesize import synthesize, unseen

RANKED_FIRST = 5          # of 5 hidden effects: every one
RMSE_FALL = 0.5
RECOVERED_WITHIN = 0.25
UNIFORM_P = 0.05          # Kolmogorov-Smirnov p of the null cases' p-values above this
UNIFORM_SEEDS = 10        # fewer null seeds cannot show whether p is uniform
# null seed k measures unseen packings from offset NULL_STRIDE (k + 1): its own,
# and never the hidden-effect data's (offset 0); its model draws its packings
# from MODEL_DRAW beyond that, so specimens and packings stay below MODEL_DRAW
NULL_STRIDE = 100
MODEL_DRAW = 50


def hidden_value(effect, value=None):
    """(parameter, value): the effect's first parameter at ``value``, by default
    the middle of its range; ValueError naming the parameter when ``value`` is
    outside the range or is the off-value (no effect hidden at all)."""
    p = effect.parameters[0]
    if value is None:
        return p, 0.5 * (p.lo + p.hi)
    value = p.check(value, f"hidden {effect.name}: {p.name}")
    if value == p.default:
        raise ValueError(f"hidden {effect.name}: {p.name} = {value:g} is its off-value; "
                         "hide no effect with the null cases instead")
    return p, value


def prove(design, base, client, address, noise=0.03, seed=0, null_seeds=20, effects=None,
          specimens=None, name="diagnosis_proof", packing_layout=None, slenderness=(),
          hidden=None, log=print):
    """Run the proof on ``design`` (a study, usually a subset of the grid a lab
    would measure) whose calibration and task cache live in the results folder
    ``base``; ``client`` and its scheduler ``address`` serve every run. The
    hidden-effect data are the model's packing means on its own packings, or
    with ``specimens``, that many replicate specimens per point on packings it
    has never seen; the null cases always are (``specimens`` or the design's
    packings per point). The model runs its packings in ``packing_layout`` at
    the measured points (default: as the measurements were made, per point
    for unseen specimens and the null cases, else on the shared packings the
    hidden-effect data were made on). ``slenderness``: UCS tests on
    specimens of these slendernesses join the design at each of its angles
    (what tells a platen's end friction from a stronger rock). ``hidden``:
    {effect: value of its first parameter} for effects not hidden at the
    middle of their range (hidden_value). Its files go
    to ``base`` / ``name``. Returns a dict: cases, null cases, totals and the
    criteria met."""
    base = Path(base)
    folder = base / name
    cache = base / "tasks"
    t_start = time.perf_counter()
    names = list(EFFECTS if effects is None else effects)
    hidden = hidden or {}
    unused = sorted(set(hidden) - set(names))
    if unused:
        raise ValueError(f"hidden values for {', '.join(unused)}, which this proof does not "
                         f"hide (it hides {', '.join(names) or 'none'})")
    # every value checked before any test runs
    sizes = {name: hidden_value(get(name), hidden.get(name)) for name in names}
    calibrated = design.with_material(
        ensure_calibrated(design, base, lambda: client, log)["material"]) \
        if design.calibration else design
    # synthesized on the calibrated material as it is, never recalibrated
    as_is = replace(calibrated, calibration=None)
    layout = packing_layout or ("per_point" if specimens else "shared")
    calibrated = calibrated.with_packing_layout(layout)
    shaped = [Point("ucs", a, 0.0, s).check() for s in slenderness
              for a in design.angles_deg] if "ucs" in design.tests else []
    cases = []
    for name in names:
        p, value = sizes[name]
        csv = folder / f"hidden_{name}.csv"
        rock = unseen(as_is, specimens) if specimens else as_is
        syn = synthesize(rock, {name: {p.name: value}}, noise, seed, csv, base,
                         scheduler=address, progress=False, replicates=bool(specimens),
                         shaped=shaped)
        t1 = time.perf_counter()
        measured = load_measurements(csv)
        diag = diagnose(calibrated, measured, client, cache, calibration_data=False)
        top = diag["ranking"][0]["effect"]
        imp = improve(calibrated, measured, top, client, cache, diagnosis=diag)
        t2 = time.perf_counter()
        write_diagnosis_report(diag, folder / name, csv.name, calibrated)
        write_improve_report(imp, folder / name)
        left_out = diagnose(calibrated, measured, client, cache,
                            candidates=[n for n in EFFECTS if n != name],
                            calibration_data=False)
        case = dict(hidden=name, parameter=p.name, hidden_value=value,
                    verdict=verdict_text(diag["verdict"]), ranked_first=top == name,
                    loop_answer=imp["answer"],
                    top=top, ranking=[(r["effect"], r["score"], r["verdict"])
                                      for r in diag["ranking"]],
                    points=len(diag["points"]),
                    recovered_value=imp["values"][p.name] if top == name else None,
                    recovered_se=imp["value_se"].get(p.name, math.nan),
                    rmse_before=imp["weighted_rmse_before"],
                    # what re-calibrating the knobs alone could reach (linearised)
                    rmse_recalibrated=math.sqrt(diag["verdict"]["misfit"]
                                                / len(diag["points"])),
                    rmse_after=imp["weighted_rmse_after"],
                    left_out_verdict=verdict_text(left_out["verdict"]),
                    runs=syn["computed"] + diag["runs_computed"] + imp["runs_computed"]
                    + left_out["runs_computed"],
                    loop_runs=diag["runs_computed"] + imp["runs_computed"],
                    loop_tests=sum(r["runs_computed"] + r["runs_cached"] for r in (diag, imp)),
                    loop_wall_s=t2 - t1, improve_evaluations=imp["evaluations"])
        case["rmse_fall"] = 1.0 - case["rmse_after"] / case["rmse_before"]
        case["recovered_error"] = (abs(imp["values"][p.name] - value) / abs(value)
                                   if top == name else math.nan)
        prof = imp["profile"] if top == name else None
        case.update(recovered_profile=prof,
                    hidden_in_interval=prof and bool(
                        prof["interval"][0] <= value <= prof["interval"][1]))
        cases.append(case)
        log(f"{name} hidden at {p.name} = {value:g}: ranked first {case['ranked_first']} "
            f"(top {top}), verdict {case['verdict']!r}; improve {fitted_text(imp)}, "
            f"weighted RMSE {case['rmse_before']:.2f} -> "
            f"{case['rmse_after']:.2f}; left out: {case['left_out_verdict']!r}; "
            f"{case['runs']} runs, loop {case['loop_wall_s']:.0f} s")
    null = null_cases(as_is, calibrated.with_packing_layout(packing_layout or "per_point"),
                      folder, base, client, address, noise, null_seeds,
                      specimens or design.packings, log, shaped)
    first = sum(c["ranked_first"] for c in cases)
    # a criterion with nothing to judge it on is None, not met
    hidden = dict(
        ranked_first=first >= math.ceil(RANKED_FIRST / len(EFFECTS) * len(cases)),
        rmse_fall=all(c["rmse_fall"] >= RMSE_FALL for c in cases if c["ranked_first"]),
        recovered=all(c["recovered_error"] <= RECOVERED_WITHIN for c in cases
                      if c["ranked_first"]),
        left_out=all(not c["left_out_verdict"].startswith("missing effect") for c in cases))
    met = {k: (v if cases else None) for k, v in hidden.items()}
    met.update(no_false_alarm=all(n["verdict"].startswith("nothing is missing") for n in null)
               if null else None,
               uniform_p=(null_uniformity(null) > UNIFORM_P) if len(null) >= UNIFORM_SEEDS
               else None)
    return dict(cases=cases, null=null, criteria_met=met, ranked_first=first,
                packing_layout=layout, slenderness=list(slenderness),
                null_uniformity=null_uniformity(null), specimens=specimens,
                noise=noise, points=(cases or null)[0]["points"],
                packings=design.packings, resolution=design.resolution,
                runs=sum(c["runs"] for c in cases) + sum(n["runs"] for n in null),
                wall_time_s=time.perf_counter() - t_start)


def null_cases(as_is, calibrated, folder, base, client, address, noise, seeds, specimens, log,
               shaped=()):
    """Measurements with no hidden effect, each seed on its own unseen
    packings with ``specimens`` replicates per point, diagnosed by the model
    on packings of its own for that seed: a p-value is conditional on the
    model's draw of packings, so p-values over seeds that shared one would
    not be independent, nor uniform when the test is calibrated."""
    if max(specimens, calibrated.packings) >= MODEL_DRAW:
        raise ValueError(f"specimens and packings of a null proof must be below {MODEL_DRAW}")
    out = []
    for k in range(seeds):
        rock = unseen(as_is, specimens, NULL_STRIDE * (k + 1))
        csv = folder / f"none_seed{100 + k}.csv"
        syn = synthesize(rock, {}, noise, 100 + k, csv, base, scheduler=address,
                         progress=False, replicates=True, shaped=shaped)
        model_seed = rock.seed + MODEL_DRAW
        diag = diagnose(calibrated, load_measurements(csv), client, base / "tasks",
                        calibration_data=False, model_seed=model_seed)
        v = diag["verdict"]
        out.append(dict(seed=100 + k, packing_seed=rock.seed, model_seed=model_seed,
                        verdict=verdict_text(v),
                        p_lack_of_fit=v["p_lack_of_fit"], sigma_dof=v["sigma_dof"],
                        p_scatter=v.get("p_scatter"),
                        points=v["points"],
                        top=diag["ranking"][0]["effect"],
                        top_p=diag["ranking"][0]["p_value"],
                        runs=syn["computed"] + diag["runs_computed"]))
        log(f"no hidden effect, seed {100 + k} (packings from {rock.seed}, the model's "
            f"from {model_seed}): "
            f"{out[-1]['verdict']!r} (p = {out[-1]['p_lack_of_fit']:.2g})")
    return out


def null_uniformity(null):
    """Kolmogorov-Smirnov p of the null cases' lack-of-fit p-values against
    the uniform distribution they have when the test is calibrated."""
    return float(stats.kstest([n["p_lack_of_fit"] for n in null], "uniform").pvalue)
