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


def trial_value(effect):
    """(parameter, value) an effect is switched on at to measure its
    signature: its first parameter halfway from the off-value to the farther
    bound."""
    p = effect.parameters[0]
    far = p.lo if abs(p.lo - p.default) > abs(p.hi - p.default) else p.hi
    return p, p.default + 0.5 * (far - p.default)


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
             default_rel_std=0.05):
    """Rank the candidate effects (default: the whole library) as explanations
    of the misfit between the study's model and the measurements, with the
    calibration knobs (default: REFIT_KNOBS) allowed to
    re-adjust. Returns a dict: verdict, ranking rows, the runs made."""
    rows = direct_rows(measurements)
    if not rows:
        raise ValueError("the measurements have no ucs, triaxial or brazilian rows to "
                         "diagnose (envelope rows are fits of the peak stresses)")
    knobs = knobs or list(REFIT_KNOBS)
    names = candidates or list(EFFECTS)
    effects = {n: get(n) for n in names}
    base_effects = dict(study.effects or {})
    ev = Evaluator(study, lambda: client, cache_dir)
    variants = {"base": to_model(study.material, base_effects)}
    for k in knobs:
        variants[f"knob:{k}"] = to_model(
            scaled_material(study.material, {k: math.exp(LOG_STEP)}), base_effects)
    trials = {n: trial_value(e) for n, e in effects.items()}
    for n, (p, value) in trials.items():
        variants[f"effect:{n}"] = to_model(study.material,
                                           dict(base_effects, **{n: {p.name: value}}))
    out = evaluate(ev, rows, variants)
    base, scatter = out["base"]
    scatter = pooled_scatter([(m.test, m.quantity) for m in rows], base, scatter)
    measured = np.array([m.value for m in rows])
    meas_std = np.array([measurement_std(m, default_rel_std) for m in rows])
    sigma = np.hypot(meas_std, scatter)
    cal = np.column_stack([(out[f"knob:{k}"][0] - base) / LOG_STEP for k in knobs])
    sens = {n: (out[f"effect:{n}"][0] - base) / (value - p.default)
            for n, (p, value) in trials.items()}
    bounds = {n: (p.lo - p.default, p.hi - p.default) for n, (p, _) in trials.items()}
    verdict, ranking = rank(base - measured, sigma, cal, sens, bounds)
    for r in ranking:
        p = trials[r["effect"]][0]
        r["parameter"] = p.name
        r["implied_value"] = p.default + r["implied_change"] if math.isfinite(
            r["implied_change"]) else math.nan
    points = [dict(test=m.test, angle_deg=m.angle_deg, confinement_mpa=m.confinement_mpa,
                   quantity=m.quantity, units=m.units, measured=m.value,
                   model=float(b), rel_error=float((b - m.value) / m.value),
                   z=float((b - m.value) / sg), fails=bool(abs((b - m.value) / sg) > FAIL_Z))
              for m, b, sg in zip(rows, base, sigma)]
    return dict(verdict=verdict, ranking=ranking, knobs=knobs,
                trials={n: (p.name, value) for n, (p, value) in trials.items()},
                runs_computed=ev.computed, points=points,
                residual=(base - measured).tolist(), sigma=sigma.tolist(),
                knob_sensitivity=[cal[:, i].tolist() for i in range(cal.shape[1])],
                effect_sensitivity={n: v.tolist() for n, v in sens.items()})
