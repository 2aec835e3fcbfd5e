"""Which physical effect is missing: the model at the measured points, its
sensitivities to the calibration knobs and to each candidate effect, and the
ranking built from them (the statistics are in pipeline.loop.ranking).

Every variant runs on the same packings as the base model, so the packing
scatter cancels in the differences; every run goes through the task cache.
"""
import math

import numpy as np

from dem_core.effects import EFFECTS, get
from pipeline.loop.compare import FAIL_Z, measurement_std, pooled_scatter
from pipeline.loop.ranking import rank
from pipeline.run.evaluator import Evaluator, packing_values
from pipeline.spec.knobs import scaled_material
from pipeline.spec.microparameters import to_model
from pipeline.spec.quantities import record_key

LOG_STEP = 0.1           # calibration knob step for the sensitivities (10 %)
# what a diagnosis lets re-adjust by default: the calibration's knobs and the
# bond friction angle, which tilts the envelope where it is not saturated
REFIT_KNOBS = ("emod_scale", "strength_scale", "friction_scale", "friction_angle_scale",
               "cohesion_scale")


def direct_rows(measurements):
    """The measurements a single virtual test gives (envelope rows are fits of
    the peak stresses, so they would count the same evidence twice)."""
    return [m for m in measurements if record_key(m.test, m.quantity) is not None]


def trial_values(effect):
    """{parameter name: value} each parameter is moved to, one at a time, to
    measure its signature: halfway from its off-value to the farther bound."""
    out = {}
    for p in effect.parameters:
        far = p.lo if abs(p.lo - p.default) > abs(p.hi - p.default) else p.hi
        out[p.name] = p.default + 0.5 * (far - p.default)
    return out


def trial_settings(effect):
    """[(parameter, {settings})]: the effect's setting that measures each
    parameter's signature. The first parameter switches the effect on; each
    further one moves from there (weak_bedding's joint friction acts only
    once its strength ratio is below 1), so its signature is the difference
    from the first's setting."""
    trial = trial_values(effect)
    first = effect.parameters[0].name
    return [(p, {first: trial[first], p.name: trial[p.name]}) for p in effect.parameters]


def signatures(out, base, effect_name, settings):
    """(n, q) d model / d parameter of one effect from its trial runs."""
    cols = []
    first = out[f"effect:{effect_name}"][0]
    for k, (p, values) in enumerate(settings):
        ref = base if k == 0 else first
        cols.append((out[_label(effect_name, k, p)][0] - ref) / (values[p.name] - p.default))
    return np.column_stack(cols)


def _label(effect_name, k, p):
    return f"effect:{effect_name}" if k == 0 else f"effect:{effect_name}:{p.name}"


def evaluate(evaluator, rows, variants):
    """{label: Model} -> {label: (packing mean (n,), packing std (n,), NaN with
    fewer than two finished packings)} at the measured ``rows``, all variants
    run as one batch."""
    points = sorted({m.point for m in rows})
    out = {}
    for label, by_point in evaluator.run(variants, points).items():
        mean, std = [], []
        for m in rows:
            vals = packing_values(by_point[m.point], record_key(m.test, m.quantity))
            ok = vals[np.isfinite(vals)]
            mean.append(ok.mean() if len(ok) else math.nan)
            std.append(ok.std(ddof=1) if len(ok) > 1 else math.nan)
        out[label] = (np.array(mean), np.array(std))
    return out


def diagnose(study, measurements, client, cache_dir, candidates=None, knobs=None,
             default_rel_std=0.05, progress=False):
    """Rank the candidate effects (default: the whole library) as explanations
    of the misfit between the study's model and the measurements, with the
    calibration knobs (default: REFIT_KNOBS) allowed to re-adjust; ``progress``
    draws a progress line while virtual tests run. Returns a dict: verdict,
    ranking rows, the runs made."""
    rows = direct_rows(measurements)
    if not rows:
        raise ValueError("the measurements have no ucs, triaxial or brazilian rows to "
                         "diagnose (envelope rows are fits of the peak stresses)")
    knobs = knobs or list(REFIT_KNOBS)
    names = candidates or list(EFFECTS)
    effects = {n: get(n) for n in names}
    base_effects = dict(study.effects or {})
    ev = Evaluator(study, lambda: client, cache_dir, progress=progress)
    variants = {"base": to_model(study.material, base_effects)}
    for k in knobs:
        variants[f"knob:{k}"] = to_model(
            scaled_material(study.material, {k: math.exp(LOG_STEP)}), base_effects)
    trials = {n: trial_settings(e) for n, e in effects.items()}
    for n, settings in trials.items():
        for k, (p, values) in enumerate(settings):
            variants[_label(n, k, p)] = to_model(study.material,
                                                 dict(base_effects, **{n: values}))
    out = evaluate(ev, rows, variants)
    base, scatter = out["base"]
    scatter = pooled_scatter([(m.test, m.quantity) for m in rows], base, scatter)
    measured = np.array([m.value for m in rows])
    meas_std = np.array([measurement_std(m, default_rel_std) for m in rows])
    sigma = np.hypot(meas_std, scatter)
    cal = np.column_stack([(out[f"knob:{k}"][0] - base) / LOG_STEP for k in knobs])
    sens = {n: signatures(out, base, n, settings) for n, settings in trials.items()}
    bounds = {n: [(p.lo - p.default, p.hi - p.default) for p, _ in settings]
              for n, settings in trials.items()}
    verdict, ranking = rank(base - measured, sigma, cal, sens, bounds)
    for r in ranking:
        params = effects[r["effect"]].parameters
        names = [p.name for p in params]
        r["parameters"] = [dict(name=p.name, implied_value=p.default + change, implied_se=se,
                                determined=det)
                           for p, change, se, det in zip(params, r["implied_change"],
                                                         r["implied_se"], r["determined"])]
        r["indistinct"] = [(names[a], names[b], c) for a, b, c in r["indistinct"]]
        if r["indistinct"] and r["verdict"].startswith("explains"):
            r["verdict"] += "; " + "; ".join(
                f"{a} and {b} cannot be told apart from these data (correlation {c:+.2f})"
                for a, b, c in r["indistinct"])
    points = [dict(test=m.test, angle_deg=m.angle_deg, confinement_mpa=m.confinement_mpa,
                   quantity=m.quantity, units=m.units, measured=m.value,
                   model=float(b), rel_error=float((b - m.value) / m.value),
                   z=float((b - m.value) / sg), fails=bool(abs((b - m.value) / sg) > FAIL_Z))
              for m, b, sg in zip(rows, base, sigma)]
    return dict(verdict=verdict, ranking=ranking, knobs=knobs,
                trials={n: trial_values(e) for n, e in effects.items()},
                runs_computed=ev.computed, points=points,
                residual=(base - measured).tolist(), sigma=sigma.tolist(),
                knob_sensitivity=[cal[:, i].tolist() for i in range(cal.shape[1])],
                effect_sensitivity={n: v.T.tolist() for n, v in sens.items()})
