"""Which physical effect is missing: the model at the measured points, its
sensitivities to the calibration knobs and to each candidate effect, and the
ranking built from them (the statistics are in pipeline.loop.ranking).

Every variant runs on the same packings as the base model, so the packing
scatter cancels in the differences; every run goes through the task cache.
With the study's packings shared by its points, the model's packing errors
correlate between points and the statistics whiten with that correlation;
with packings of their own at each point (``packing_layout`` "per_point", as
a lab's cores are) the points are independent.
"""
from dataclasses import replace
import math

import numpy as np

from dem_core.effects import EFFECTS, get
from pipeline.loop.compare import FAIL_Z
from pipeline.loop.noise import key_name, packing_correlation, residual_sigma
from pipeline.loop.plan import leading, next_tests
from pipeline.loop.plan_points import (candidates as planned_tests, quantities_of,
                                       relative_sigma)
from pipeline.loop.ranking import ALPHA, rank
from pipeline.loop.scatter import implied_size, scatter_test, with_scatter
from pipeline.loop.trials import (bounds as coordinate_bounds, implied, label as trial_label,
                                  signatures, trial_settings, trial_step, trial_values)
from pipeline.run.evaluator import Evaluator, packing_values
from pipeline.spec.knobs import knob_range, scaled_material
from pipeline.spec.measurements import Measurement, load_measurements, shape_text
from pipeline.spec.microparameters import to_model
from pipeline.spec.quantities import record_key

LOG_STEP = 0.1           # calibration knob step for the sensitivities (10 %)
# what a diagnosis lets re-adjust by default: the calibration's knobs and the
# bond friction angle, which tilts the envelope where it is not saturated
REFIT_KNOBS = ("emod_scale", "strength_scale", "friction_scale", "friction_angle_scale",
               "cohesion_scale")


def knob_step(name, material):
    """The log step of knob ``name``'s sensitivity on ``material``: up by
    LOG_STEP, or down where up would leave the materials the engine accepts
    (a bond friction angle past 89 deg on a steep material)."""
    return LOG_STEP if math.exp(LOG_STEP) <= knob_range(name, material)[1] else -LOG_STEP


def noise_key(m):
    """The points whose scatters pool with measurement ``m``'s: one test and
    quantity on one specimen shape (a short specimen scatters more, its end
    cones varying from specimen to specimen)."""
    shape = "" if m.point.standard else f" H/W {m.slenderness:g}"
    return (m.test + shape, m.quantity)


def direct_rows(measurements):
    """The measurements a single virtual test gives (envelope rows are fits of
    the peak stresses, so they would count the same evidence twice)."""
    return [m for m in measurements if record_key(m.test, m.quantity) is not None]


def diagnosis_rows(study, measurements, calibration_data=True):
    """The rows a diagnosis compares: the measurements' direct rows and, with
    ``calibration_data``, the direct rows of the lab file the study was
    calibrated on at points the measurements do not measure themselves. Those
    hold the knobs: without them a re-calibration may absorb what the
    calibration data forbid (on seven E(angle) points five knobs took five
    degrees of freedom, and nothing could be significant)."""
    rows = [dict(m=m, source="measurements") for m in direct_rows(measurements)]
    if calibration_data and study.calibration:
        have = {(m.point, m.quantity) for m in direct_rows(measurements)}
        rows += [dict(m=m, source="calibration")
                 for m in direct_rows(load_measurements(study.calibration["measurements"]))
                 if (m.point, m.quantity) not in have]
    return rows


def evaluate(evaluator, rows, variants):
    """{label: Model} -> {label: (packing mean (n,), packing std (n,), NaN with
    fewer than two finished packings, finished packings (n,), the packings'
    values (n, packings), nan where one failed)} at the measured ``rows``, all
    variants run as one batch."""
    points = sorted({m.point for m in rows})
    out = {}
    for label, by_point in evaluator.run(variants, points).items():
        mean, std, count, each = [], [], [], []
        for m in rows:
            vals = packing_values(by_point[m.point], record_key(m.test, m.quantity))
            ok = vals[np.isfinite(vals)]
            mean.append(ok.mean() if len(ok) else math.nan)
            std.append(ok.std(ddof=1) if len(ok) > 1 else math.nan)
            count.append(len(ok))
            each.append(vals)
        width = max(len(v) for v in each)
        values = np.array([np.pad(v, (0, width - len(v)), constant_values=np.nan)
                           for v in each])
        out[label] = (np.array(mean), np.array(std), np.array(count), values)
    return out


def diagnose(study, measurements, client, cache_dir, candidates=None, knobs=None,
             default_rel_std=0.05, progress=False, calibration_data=True, plan_runs=False,
             model_seed=None):
    """Rank the candidate effects (default: the whole library) as explanations
    of the misfit between the study's model and the measurements, with the
    calibration knobs (default: REFIT_KNOBS) allowed to re-adjust, held by the
    study's calibration data (``calibration_data``, see diagnosis_rows);
    ``progress`` draws a progress line while virtual tests run. Returns a
    dict: verdict, ranking rows, the tests to measure next
    (pipeline.loop.plan; ``plan_runs``: from sensitivities run at every
    candidate test on one packing, else interpolated), the virtual tests run
    and those taken from the task cache. ``model_seed``: the model's values
    at the measured points (and their scatter) come from packings drawn from
    this seed instead of the study's; the sensitivities stay differences on
    the study's packings, where each variant's packing scatter cancels. A
    p-value is conditional on the model's one draw of packings: a proof of
    the statistics redraws it for each noise seed, as a repeated experiment
    would."""
    if not direct_rows(measurements):
        raise ValueError("the measurements have no ucs, triaxial or brazilian rows to "
                         "diagnose (envelope rows are fits of the peak stresses)")
    sources = diagnosis_rows(study, measurements, calibration_data)
    rows = [r["m"] for r in sources]
    knobs = knobs or list(REFIT_KNOBS)
    names = candidates or list(EFFECTS)
    effects = {n: get(n) for n in names}
    base_effects = dict(study.effects or {})
    ev = Evaluator(study, lambda: client, cache_dir, progress=progress)
    variants = {"base": to_model(study.material, base_effects)}
    steps = {k: knob_step(k, study.material) for k in knobs}
    for k in knobs:
        variants[f"knob:{k}"] = to_model(
            scaled_material(study.material, {k: math.exp(steps[k])}), base_effects)
    trials = {n: trial_settings(e) for n, e in effects.items()}
    for n, settings in trials.items():
        for k, (p, values) in enumerate(settings):
            variants[trial_label(n, k, p)] = to_model(study.material,
                                                      dict(base_effects, **{n: values}))
    out = evaluate(ev, rows, variants)
    if model_seed is not None:
        out["drawn"] = evaluate_beside(ev, replace(study, seed=model_seed), rows,
                                       {"base": variants["base"]})["base"]
    out, kept, unmeasured = measurable(out, rows)
    rows, sources = [rows[i] for i in kept], [sources[i] for i in kept]
    ref = out["base"]
    base, packing_std, packings, each = out.get("drawn", ref)
    measured = np.array([m.value for m in rows])
    keys = [noise_key(m) for m in rows]
    rho = packing_correlation(keys, each) if study.packing_layout == "shared" else {}
    noise = residual_sigma(keys, base, packing_std, packings, measured, [m.std for m in rows],
                           [m.n for m in rows], [m.scatter for m in rows], default_rel_std, rho)
    sigma = noise.sigma
    cal = np.column_stack([(out[f"knob:{k}"][0] - ref[0]) / steps[k] for k in knobs])
    sens = {n: signatures(out, ref[0], n, settings) for n, settings in trials.items()}
    bounds = {n: [coordinate_bounds(n, p) for p, _ in settings]
              for n, settings in trials.items()}
    spread = scatter_test(keys, (measured, [m.scatter for m in rows], [m.n for m in rows]),
                          (base, packing_std, packings), [m.own_std for m in rows], rho)
    both = spread["p_value"] is not None
    verdict, ranking = rank(base - measured, sigma, cal, sens, bounds, noise,
                            alpha=ALPHA / 2 if both else ALPHA)
    verdict["packing_correlation"] = {key_name(k): v for k, v in sorted(rho.items())}
    if both:
        first = {n: settings[0] for n, settings in trials.items()}
        sizes = {n: implied_size(spread, keys, out[f"effect:{n}"][:3],
                                 trial_step(n, p, values), ref[:3])
                 for n, (p, values) in first.items()}
        verdict, ranking = with_scatter(verdict, ranking, spread, sizes,
                                        {n: b[0] for n, b in bounds.items()}, ALPHA)
        verdict["scatter"] = spread["per_quantity"]
    for r in ranking:
        params = effects[r["effect"]].parameters
        names = [p.name for p in params]
        r["parameters"] = []
        for p, change, se, det, s in zip(params, r["implied_change"], r["implied_se"],
                                         r["determined"], r["sized"]):
            value, value_se = implied(r["effect"], p, change, se)
            r["parameters"].append(dict(name=p.name, implied_value=value, implied_se=value_se,
                                        determined=det, sized=s))
        r["indistinct"] = [(names[a], names[b], c) for a, b, c in r["indistinct"]]
        if "scatter_change" in r:
            r["scatter_value"] = implied(r["effect"], params[0], r["scatter_change"], 0.0)[0]
        if r["indistinct"] and r["verdict"].startswith("explains"):
            r["verdict"] += "; " + "; ".join(
                f"{a} and {b} cannot be told apart from these data (correlation {c:+.2f})"
                for a, b, c in r["indistinct"])
    points = [dict(test=m.test, angle_deg=m.angle_deg, confinement_mpa=m.confinement_mpa,
                   slenderness=m.slenderness, quantity=m.quantity, units=m.units,
                   measured=m.value, source=src["source"],
                   model=float(b), rel_error=float((b - m.value) / m.value),
                   z=float((b - m.value) / sg), fails=bool(abs((b - m.value) / sg) > FAIL_Z),
                   specimens=m.n, packings=int(n_model), sigma_measured=float(s_lab),
                   sigma_model=float(s_model))
              for m, src, b, sg, n_model, s_lab, s_model in zip(
                  rows, sources, base, sigma, packings, noise.measured, noise.model)]
    result = dict(verdict=verdict, ranking=ranking, knobs=knobs, unmeasured=unmeasured,
                  kept_rows=kept,
                  calibration_data=calibration_data, packing_layout=study.packing_layout,
                  model_seed=model_seed,
                  trials={n: trial_values(e) for n, e in effects.items()},
                  points=points,
                  residual=(base - measured).tolist(), sigma=sigma.tolist(),
                  knob_sensitivity=[cal[:, i].tolist() for i in range(cal.shape[1])],
                  effect_sensitivity={n: v.T.tolist() for n, v in sens.items()})
    result["next_tests"] = next_tests(result, study.confinements_mpa, computed=(
        planned(study, result, ev, variants, trials, steps) if plan_runs else None))
    result["runs_computed"], result["runs_cached"] = ev.computed, ev.cached
    return result


def measurable(out, rows):
    """(out, the indices of the rows kept, the others in words): ``out`` of
    evaluate without the rows where a variant's packings all gave no value (a
    modulus whose window held too few records), which the linear algebra
    cannot weigh."""
    keep = np.all([np.isfinite(v[0]) for v in out.values()], axis=0)
    if keep.all():
        return out, list(range(len(rows))), []
    lost = [f"{m.test}{shape_text(m.slenderness)} "
            f"{m.quantity} at {m.angle_deg:g} deg (line {m.line})"
            for m, k in zip(rows, keep) if not k]
    if not keep.any():
        raise ValueError("no measured point has a model value in every variant: "
                         + ", ".join(lost))
    out = {label: tuple(a[keep] for a in v) for label, v in out.items()}
    return out, [int(i) for i in np.flatnonzero(keep)], lost


def evaluate_beside(ev, study, rows, variants, packings=None):
    """evaluate on ``study``'s packings (``packings(point)`` of them, default
    the study's) through ``ev``'s client and cache, its runs counted in
    ``ev``'s."""
    other = Evaluator(study, ev.client, ev.cache, packings=packings,
                      progress=ev.progress is not None)
    out = evaluate(other, rows, variants)
    ev.computed += other.computed
    ev.cached += other.cached
    return out


def planned(study, result, ev, variants, trials, steps):
    """{candidate test: [(quantity, vector)]} with the sensitivities run there,
    on the study's first packing, for the model, its knobs (``steps``: {knob:
    the log step of its sensitivity}) and the three leading candidates (the
    vectors pipeline.loop.plan.next_tests takes)."""
    cols = leading(result["ranking"], result["verdict"])
    points = result["points"]
    tests = planned_tests(points, study.confinements_mpa)
    rows = [Measurement(t, a, c, q, math.nan, math.nan, 0, slenderness=s)
            for t, a, c, s in tests for q in quantities_of(points, t)]
    labels = ["base"] + [f"knob:{k}" for k in steps] + list(dict.fromkeys(
        trial_label(n, j, trials[n][j][0]) for n, js in cols.items() for j in range(max(js) + 1)))
    out = evaluate_beside(ev, study, rows, {label: variants[label] for label in labels},
                          packings=lambda point: 1)
    base = out["base"][0]
    parts = [(out[f"knob:{k}"][0] - base) / step for k, step in steps.items()]
    for n, js in cols.items():
        sig = signatures(out, base, n, [trials[n][j] for j in range(max(js) + 1)])
        parts += [sig[:, j] for j in js]
    vectors = {}
    for i, m in enumerate(rows):
        rel = relative_sigma(points, result["sigma"], m.test, m.quantity, m.slenderness)
        vec = np.array([base[i], math.nan if rel is None else rel] + [c[i] for c in parts])
        vectors.setdefault((m.test, m.angle_deg, m.confinement_mpa, m.slenderness), []).append(
            (m.quantity, vec))
    return vectors
