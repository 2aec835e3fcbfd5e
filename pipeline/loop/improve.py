"""Add an effect and refit: the effect's parameter and the calibration knobs
fitted together to the measurements, re-run, with the error before and after."""
import math

import numpy as np
from scipy import optimize

from dem_core.effects import get
from pipeline.loop.diagnose import REFIT_KNOBS, diagnose, direct_rows, evaluate, trial_value
from pipeline.loop.ranking import projector
from pipeline.run.evaluator import Evaluator
from pipeline.spec.knobs import KNOBS, scaled_material
from pipeline.spec.microparameters import to_model


def improve(study, measurements, effect, client, cache_dir, knobs=None, diagnosis=None,
            max_evals=6, default_rel_std=0.05):
    """Switch ``effect`` on, fit its first parameter together with the
    calibration knobs to the measurements (weighted least squares, scipy,
    reusing the diagnosis' sensitivities as the Jacobian, from the better of
    the diagnosis' implied value and its trial value), re-run, and return the
    points before and after with the weighted RMSE of each. The fit never ends
    worse than it started: when no point with the effect on beats the model
    without it, the model without it is returned (``kept_start``)."""
    rows = direct_rows(measurements)
    e = get(effect)
    p = e.parameters[0]
    knobs = knobs or list(REFIT_KNOBS)
    diagnosis = diagnosis or diagnose(study, measurements, client, cache_dir, [effect],
                                      knobs, default_rel_std)
    row = next(r for r in diagnosis["ranking"] if r["effect"] == effect)
    ev = Evaluator(study, lambda: client, cache_dir)
    measured = np.array([m.value for m in rows])
    sigma = np.array(diagnosis["sigma"])
    base_effects = dict(study.effects or {})

    def variant(x):
        value = float(np.clip(x[0], p.lo, p.hi))
        material = scaled_material(study.material, {k: math.exp(v) for k, v in
                                                    zip(knobs, x[1:])})
        return to_model(material, dict(base_effects, **{effect: {p.name: value}}))

    seen = {}

    def fun(x):
        key = tuple(np.round(x, 12))
        if key not in seen:
            mean, _ = evaluate(ev, rows, {"x": variant(x)})["x"]
            seen[key] = (x.copy(), (mean - measured) / sigma)
        return seen[key][1]

    jac = np.column_stack([np.array(diagnosis["effect_sensitivity"][effect])]
                          + [np.array(c) for c in diagnosis["knob_sensitivity"]]) / sigma[:, None]
    lo = np.concatenate([[p.lo], [math.log(KNOBS[k].lo) for k in knobs]])
    hi = np.concatenate([[p.hi], [math.log(KNOBS[k].hi) for k in knobs]])
    # the trial value's runs are the diagnosis' own (the task cache has them)
    starts = [np.clip(np.concatenate([[v], np.zeros(len(knobs))]), lo, hi)
              for v in (row["implied_value"], trial_value(e)[1]) if math.isfinite(v)]
    x0 = min(starts, key=lambda x: float(fun(x) @ fun(x)))
    optimize.least_squares(fun, x0, jac=lambda x: jac, bounds=(lo, hi),
                           max_nfev=max_evals, xtol=1e-3, ftol=1e-3)
    best_x, best_r = min(seen.values(), key=lambda v: float(v[1] @ v[1]))
    before = np.array(diagnosis["residual"]) / sigma
    kept_start = float(before @ before) <= float(best_r @ best_r)
    if kept_start:
        best_x, best_r = np.concatenate([[p.default], np.zeros(len(knobs))]), before
    # standard error of the fitted value with the knobs free: one over the
    # part of its weighted signature that the knobs cannot mimic
    own = np.linalg.norm(projector(jac[:, 1:]) @ jac[:, 0])
    return dict(effect=effect, parameter=p.name, value=float(np.clip(best_x[0], p.lo, p.hi)),
                value_se=float(1.0 / own) if own > 0 else math.inf,
                knobs={k: math.exp(v) for k, v in zip(knobs, best_x[1:])},
                weighted_rmse_before=float(np.sqrt(np.mean(before ** 2))),
                weighted_rmse_after=float(np.sqrt(np.mean(best_r ** 2))),
                points_before=diagnosis["points"],
                rel_error_after=(best_r * sigma / measured).tolist(),
                z_after=best_r.tolist(),
                evaluations=len(seen), runs_computed=ev.computed, kept_start=kept_start)
