"""Add an effect and refit: the effect's parameters and the calibration knobs
fitted together to the measurements, re-run, with the error before and after."""
import math
from dataclasses import replace

import numpy as np
from scipy import optimize

from dem_core.effects import get
from pipeline.loop.diagnose import (REFIT_KNOBS, diagnose, diagnosis_rows, evaluate,
                                    evaluate_beside, noise_key)
from pipeline.loop.noise import covariance, key_correlation, key_name
from pipeline.loop.profile import PROBES, profile
from pipeline.loop.ranking import errors, joint, projector, tail
from pipeline.loop.refine import EVALS, Knobs, fit_by_reruns, polish, search
from pipeline.loop.scatter import EXPLAINS_SCATTER
from pipeline.loop.trials import coordinate, per_coordinate, trial_settings, value_at
from pipeline.loop.verdict import loop_answer, rerun_promotes
from pipeline.run.evaluator import Evaluator
from pipeline.spec.knobs import knob_range, scaled_material
from pipeline.spec.microparameters import to_model

# the confirmation's packings: seeds this far beyond the model's, clear of those
# the proofs give their specimens and model draws (pipeline.workflow) and below
# the stride of a point's own packings (pipeline.spec.layout)
CONFIRM_DRAW = 7000


def improve(study, measurements, effect, client, cache_dir, knobs=None, diagnosis=None,
            max_evals=6, default_rel_std=0.05, progress=False, calibration_data=True,
            probes=PROBES, refine_evals=EVALS):
    """Switch ``effect`` on, fit all its parameters together with the
    calibration knobs to the measurements (weighted least squares, scipy,
    reusing the diagnosis' sensitivities as the Jacobian, from the better of
    the diagnosis' implied values and its first trial setting), re-run, and
    return the points before and after with the weighted RMSE of each. The fit
    never ends worse than it started: when no point with the effect on beats
    the model without it, the model without it is returned (``kept_start``).
    An effect the diagnosis found in the scatter between specimens keeps the
    size that scatter implies, and only its other parameters and the knobs are
    fitted to the means: a scatter moves the means as a strength knob does, so
    the means cannot size it (``sized_by`` says which).
    ``progress`` draws a progress line while virtual tests run; with a
    ``diagnosis`` its own rows are compared (``calibration_data`` applies to
    the diagnosis made here without one). ``probes``: re-runs per side for
    the profile interval of the effect's first parameter
    (pipeline.loop.profile; 0: none), which also count as evaluations; a
    probe whose own run rises where the knobs' linear re-fit says it does not
    takes up to refine.POLISH runs more, the knobs fitted by re-runs.
    Where the fit leaves structure beyond the noise, the effect's parameters
    are searched by at most ``refine_evals`` re-runs more, then the knobs
    re-fitted by a few re-runs with the effect held (pipeline.loop.refine;
    0: neither), the fit the best run (``refined``: what the linearised fit
    left, or None where no search ran).
    ``answer``: the loop's answer after the diagnosis and this re-run
    (pipeline.loop.verdict.loop_answer); ``confirmation``: where the re-run
    would overrule the diagnosis, the lack of fit of the fit run once more on
    packings none of its runs had (seed ``seed``), else None."""
    params = get(effect).parameters
    q = len(params)
    knobs = knobs or list(REFIT_KNOBS)
    diagnosis = diagnosis or diagnose(study, measurements, client, cache_dir, [effect],
                                      knobs, default_rel_std, progress, calibration_data)
    layout = diagnosis.get("packing_layout", "shared")
    if layout != study.packing_layout:
        # its sensitivities and sigmas belong to the other packings
        raise ValueError(f"the diagnosis ran the model's packings {layout}, this study runs "
                         f"them {study.packing_layout}")
    if diagnosis.get("model_seed") not in (None, study.seed):
        raise ValueError(f"the diagnosis drew the model's packings from seed "
                         f"{diagnosis['model_seed']}, this study runs seed {study.seed}")
    # the rows the diagnosis compared, its sensitivities' rows
    rows = [r["m"] for r in diagnosis_rows(study, measurements,
                                           diagnosis.get("calibration_data", True))]
    rows = [rows[i] for i in diagnosis.get("kept_rows", range(len(rows)))]
    row = next(r for r in diagnosis["ranking"] if r["effect"] == effect)
    ev = Evaluator(study, lambda: client, cache_dir, progress=progress)
    measured = np.array([m.value for m in rows])
    sigma = np.array(diagnosis["sigma"])
    base_effects = dict(study.effects or {})
    ranges = [knob_range(k, study.material) for k in knobs]
    # the effect's parameters in the coordinates the diagnosis sized them in
    # (pipeline.loop.trials), the knobs in their logarithms
    lo = np.array([coordinate(effect, p, p.lo) for p in params]
                  + [math.log(a) for a, _ in ranges])
    hi = np.array([coordinate(effect, p, p.hi) for p in params]
                  + [math.log(b) for _, b in ranges])

    def coordinates(values):
        return [coordinate(effect, p, v) for p, v in zip(params, values)]

    def variant(x):
        x = np.clip(x, lo, hi)
        material = scaled_material(study.material, {k: math.exp(v) for k, v in
                                                    zip(knobs, x[q:])})
        return to_model(material, dict(base_effects, **{
            effect: {p.name: value_at(effect, p, v) for p, v in zip(params, x[:q])}}))

    seen = {}

    def best_seen():
        # the run with the least unweighted misfit of all made so far
        return min(seen.values(), key=lambda v: float(v[1] @ v[1]))

    def run(x):
        key = tuple(np.round(x, 12))
        if key not in seen:
            mean, _, _, each = evaluate(ev, rows, {"x": variant(x)})["x"]
            seen[key] = (x.copy(), (mean - measured) / sigma, each / sigma[:, None])
        return seen[key]

    def fun(x):
        return run(x)[1]

    jac = np.column_stack([np.array(c) for c in diagnosis["effect_sensitivity"][effect]]
                          + [np.array(c) for c in diagnosis["knob_sensitivity"]]) / sigma[:, None]
    knob_action = Knobs(jac[:, q:], measured + np.array(diagnosis["residual"]), measured, sigma)

    def jac_at(r):
        # the effect's secant signatures, the knobs' at the run
        return np.column_stack([jac[:, :q], knob_action.at(r)])
    by_scatter = row.get("verdict") == EXPLAINS_SCATTER
    free = np.ones(len(lo), bool)
    free[0] = not by_scatter
    if by_scatter:
        tries = [[float(np.clip(row["scatter_value"], params[0].lo, params[0].hi))]
                 + [p.default for p in params[1:]]]
    else:
        # a parameter the data neither score nor size starts at its off-value
        implied = [r["implied_value"] if r.get("determined", True) or r.get("sized")
                   else p.default for r, p in zip(row["parameters"], params)]
        first = trial_settings(get(effect))[0][1]
        # the first trial setting's runs are the diagnosis' own (the task cache has them)
        tries = [[first.get(p.name, p.default) for p in params]]
        if math.isfinite(implied[0]):
            tries.insert(0, [x if math.isfinite(x) else p.default
                             for x, p in zip(implied, params)])
    starts = [np.clip(np.concatenate([coordinates(v), np.zeros(len(knobs))]), lo, hi)
              for v in tries]
    x0 = min(starts, key=lambda x: float(fun(x) @ fun(x)))

    def with_free(z):
        x = x0.copy()
        x[free] = z
        return x

    optimize.least_squares(lambda z: fun(with_free(z)), x0[free],
                           jac=lambda z: jac_at(fun(with_free(z)))[:, free],
                           bounds=(lo[free], hi[free]), max_nfev=max_evals, xtol=1e-3,
                           ftol=1e-3)
    cov = residual_covariance(diagnosis, rows)
    seen_rank = int(np.linalg.matrix_rank(jac[:, free]))
    refined = None
    if refine_evals and not by_scatter:
        x1, r1, _ = best_seen()
        linear = rerun_lack_of_fit(r1 * sigma, cov, diagnosis["verdict"], seen_rank)
        # structure left may be the linearisation's: the effect searched by re-runs
        if linear is not None and not linear["within_noise"]:
            n0 = len(seen)
            fun(search(fun, x1, knob_action, q, lo, hi, refine_evals))
            polish(fun, best_seen()[0], knob_action, q, lo, hi)
            refined = dict(evaluations=len(seen) - n0, lack_of_fit_linear=linear,
                           weighted_rmse_linear=float(np.sqrt(np.mean(r1 ** 2))))
    best_x, best_r, _ = best_seen()
    at_fit = jac_at(best_r)
    if by_scatter:
        # the first parameter's error is the scatter's; the rest are fitted with the knobs
        se, corr = np.full(q, row["scatter_se"]), np.eye(q)
        if q > 1:
            se[1:], corr[1:, 1:] = parameter_errors(at_fit[:, 1:], q - 1)
    else:
        se, corr = parameter_errors(at_fit, q)
    before = np.array(diagnosis["residual"]) / sigma
    kept_start = float(before @ before) <= float(best_r @ best_r)
    prof = None
    if kept_start:
        best_x = np.array(coordinates([p.default for p in params]) + [0.0] * len(knobs))
        best_r = before
    elif probes and not by_scatter:
        # its re-runs bound the size; the fit stays the optimiser's. A probe whose
        # own run belies the knobs' linear re-fit has them fitted by re-runs
        rest = free & (np.arange(len(free)) != 0)
        prof = dict(in_values(profile(fun, best_x, at_fit, free, lo, hi, se[0],
                                      lambda x: fit_by_reruns(
                                          fun, x, lambda r: jac_at(r)[:, rest], rest, lo, hi),
                                      probes, draws=lambda x: run(x)[2]),
                              lambda x: value_at(effect, params[0], x)),
                    parameter=params[0].name)
    values = [value_at(effect, p, v) for p, v in zip(params, np.clip(best_x[:q], lo[:q],
                                                                     hi[:q]))]
    se = [e * per_coordinate(effect, p.name, v) for p, e, v in zip(params, se, values)]
    # the knobs and the effect's parameters the fit moved, as many as the data see
    left = None if kept_start else rerun_lack_of_fit(best_r * sigma, cov, diagnosis["verdict"],
                                                     seen_rank)
    confirmation = None
    if rerun_promotes(diagnosis, effect, left):
        # the fit is the least misfit of its runs, which scatter: before it
        # overrules the diagnosis it runs once more on packings none of them had
        fresh = replace(study, seed=study.seed + CONFIRM_DRAW)
        mean = evaluate_beside(ev, fresh, rows, {"x": variant(best_x)})["x"][0]
        confirmation = dict(rerun_lack_of_fit(mean - measured, cov, diagnosis["verdict"],
                                              seen_rank), seed=fresh.seed)
    res = dict(effect=effect, values={p.name: float(v) for p, v in zip(params, values)},
               value_se={p.name: float(e) for p, e in zip(params, se)},
               correlation=corr.tolist(), profile=prof,
               knobs={k: math.exp(v) for k, v in zip(knobs, best_x[q:])},
               weighted_rmse_before=float(np.sqrt(np.mean(before ** 2))),
               weighted_rmse_after=float(np.sqrt(np.mean(best_r ** 2))),
               points_before=diagnosis["points"],
               rel_error_after=(best_r * sigma / measured).tolist(),
               z_after=best_r.tolist(),
               evaluations=len(seen) + (confirmation is not None),
               runs_computed=ev.computed, runs_cached=ev.cached, kept_start=kept_start,
               lack_of_fit_after=left, confirmation=confirmation, refined=refined,
               sized_by="the scatter between specimens" if by_scatter else "the means")
    res["answer"] = loop_answer(diagnosis, res)
    return res


def in_values(prof, value):
    """A profile of a parameter's coordinate (pipeline.loop.profile) in the
    parameter's values, ``value(x)`` the value at coordinate x."""
    return dict(prof, interval=tuple(value(x) for x in prof["interval"]),
                points=[(value(x), rise) for x, rise in prof["points"]],
                scatter=[(value(x), sd) for x, sd in prof["scatter"]],
                refitted=[value(x) for x in prof["refitted"]])


def rerun_lack_of_fit(residual, cov, verdict, fitted):
    """The lack-of-fit test of the re-run fit's ``residual`` (model -
    measured) with the diagnosis' covariance ``cov`` of the residuals, as the
    diagnosis tests the linearised one (``verdict``: its verdict): ``fitted``
    parameters (knobs and the effect's) use up degrees of freedom, the sigmas
    are estimated on its sigma_dof (F), at its level (the means'). {misfit,
    dof, p_value, within_noise}; None where nothing is left to test."""
    dof = len(residual) - fitted
    if dof < 1:
        return None
    ss = float(residual @ np.linalg.solve(cov, residual))
    p = tail(ss, dof, verdict["sigma_dof"])
    return dict(misfit=ss, dof=dof, p_value=p, within_noise=bool(p > verdict["level"]))


def residual_covariance(diagnosis, rows):
    """The covariance of the residuals at the diagnosis' points (``rows``
    their measurements), as the diagnosis weighed them: its sigmas, and where
    the model's packings are shared, the model parts of one test and
    quantity correlated as it measured."""
    keys = [key_name(noise_key(m)) for m in rows]
    model = np.array([p["sigma_model"] for p in diagnosis["points"]])
    return covariance(np.array(diagnosis["sigma"]) ** 2, model ** 2, key_correlation(
        keys, diagnosis["verdict"].get("packing_correlation", {})))


def parameter_errors(jac, q):
    """Standard errors and correlation of the first ``q`` parameters of a
    weighted Jacobian with the other columns (the knobs) free, as the
    diagnosis' joint fit has them (pipeline.loop.ranking.joint). A parameter
    with no signature of its own has an infinite error."""
    seen, cov = joint(projector(jac[:, q:]) @ jac[:, :q], jac[:, :q])
    se = np.full(q, math.inf)
    corr = np.eye(q)
    if len(seen):
        se[seen], corr[np.ix_(seen, seen)] = errors(cov)
    return se, corr
