"""improve's own rules on a model whose response is written down (no DEM runs):
it never ends worse than it started, and it starts from the better of the
diagnosis' implied value and its trial value."""
import math

import numpy as np
import pytest

from pipeline.loop import diagnose as diagnose_module, improve as improve_module
from pipeline.loop.refine import POLISH
from pipeline.loop.scatter import EXPLAINS_SCATTER
from pipeline.spec.measurements import load_measurements

MEASURED = np.array([60.0, 33.0, 6.6])
BEFORE = np.array([3.0, -1.5, 0.4])          # model without the effect minus measured
SIGMA = np.array([1.5, 1.0, 0.3])
KNOB = np.array([0.0, 30.0, 0.0])            # d mean / d log emod_scale: E follows E*


@pytest.fixture()
def measurements(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("test,angle_deg,confinement_mpa,quantity,value,std\n"
                    "ucs,0,0,peak_stress,60,\nucs,0,0,youngs_modulus,33,\n"
                    "brazilian,0,,tensile_strength,6.6,\n")
    return load_measurements(path)


def _written_model(monkeypatch, study, response):
    """evaluate() replaced by mean = measured + BEFORE + response(friction)
    + KNOB log(emod_scale)."""
    calls = []
    e0 = study.model().material.mica_mica.emod

    def evaluate(ev, rows, variants):
        (label, model), = variants.items()
        friction = model.effect_values().get("platen_friction", {}).get("friction", 0.0)
        calls.append(friction)
        knob = np.log(model.material.mica_mica.emod / e0)
        return _as_runs(label, MEASURED + BEFORE + response(friction) + KNOB * knob)
    monkeypatch.setattr(improve_module, "evaluate", evaluate)
    return calls


def _as_runs(label, mean):
    """evaluate()'s answer for a written-down model: one exact packing."""
    return {label: (mean, None, np.ones(len(mean)), mean[:, None])}


def _diagnosis(implied, signature):
    return dict(ranking=[dict(effect="platen_friction",
                              parameters=[dict(name="friction", implied_value=implied)])],
                sigma=SIGMA.tolist(), residual=BEFORE.tolist(),
                points=[dict(sigma_model=0.0)] * 3,
                verdict=dict(verdict="missing effect: platen_friction", effect="platen_friction",
                             sigma_dof=np.inf, level=0.01),
                effect_sensitivity={"platen_friction": [signature.tolist()]},
                knob_sensitivity=[KNOB.tolist()])


def test_an_effect_that_only_hurts_leaves_the_model_as_it_was(tiny_study, measurements,
                                                              monkeypatch):
    """One evaluation allowed: the fit cannot get back to no friction, and every
    point it tried is worse than the model without the effect."""
    hurts = BEFORE / 0.3                           # any friction adds to every residual
    _written_model(monkeypatch, tiny_study, lambda f: f * hurts)
    res = improve_module.improve(tiny_study, measurements, "platen_friction", None, None,
                                 knobs=["emod_scale"], diagnosis=_diagnosis(0.5, hurts),
                                 max_evals=1, refine_evals=0)
    assert res["kept_start"] and res["values"] == {"friction": 0.0}
    assert res["weighted_rmse_after"] == res["weighted_rmse_before"]


def test_the_fit_starts_from_the_better_start_and_finds_the_size(tiny_study, measurements,
                                                                 monkeypatch):
    """The implied value (0.9) is worse than the trial value (0.5) here: the
    fit starts from the trial value's runs and lands on the friction of 0.4 that
    cancels the misfit."""
    helps = -BEFORE / 0.4
    calls = _written_model(monkeypatch, tiny_study, lambda f: f * helps)
    res = improve_module.improve(tiny_study, measurements, "platen_friction", None, None,
                                 knobs=["emod_scale"], diagnosis=_diagnosis(0.9, helps))
    assert calls[:2] == [0.9, 0.5] and not res["kept_start"]
    assert res["values"]["friction"] == pytest.approx(0.4, abs=0.01)
    assert res["weighted_rmse_after"] < 0.05 * res["weighted_rmse_before"]
    # 3 points, the E knob and the friction fitted: one degree of freedom left
    after = res["lack_of_fit_after"]
    assert after["dof"] == 1 and after["within_noise"]
    assert after["misfit"] == pytest.approx(3 * res["weighted_rmse_after"] ** 2)
    # a named effect stays named: the loop's answer is the diagnosis' verdict
    assert res["answer"] == "missing effect: platen_friction"


@pytest.mark.parametrize("elsewhere, named", [(0.0, True), (4.0, False)])
def test_a_re_run_overrules_the_diagnosis_only_where_other_packings_agree(
        tiny_study, measurements, monkeypatch, elsewhere, named):
    """The diagnosis said structure remains; the friction, re-run, cancels the
    misfit on the model's packings. The same fit is run once more on packings
    no run of it had (seed + CONFIRM_DRAW): where those also leave the misfit
    within the noise the friction is named; where they leave the UCS
    ``elsewhere`` sigmas off (misfit 16 on one degree of freedom) it is not."""
    helps = -BEFORE / 0.4
    _written_model(monkeypatch, tiny_study, lambda f: f * helps)
    written = improve_module.evaluate
    seeds = []

    def evaluate(ev, rows, variants):
        seeds.append(ev.study.seed)
        out = written(ev, rows, variants)
        if ev.study.seed != tiny_study.seed:
            (label, (mean, *_)), = out.items()
            out = _as_runs(label, mean + np.array([elsewhere * SIGMA[0], 0.0, 0.0]))
        return out
    monkeypatch.setattr(improve_module, "evaluate", evaluate)
    # the confirmation runs through diagnose.evaluate_beside, on its own packings
    monkeypatch.setattr(diagnose_module, "evaluate", evaluate)
    diagnosis = _diagnosis(0.9, helps)
    diagnosis["verdict"].update(verdict="structure remains that no candidate explains",
                                effect=None)
    res = improve_module.improve(tiny_study, measurements, "platen_friction", None, None,
                                 knobs=["emod_scale"], diagnosis=diagnosis)
    assert res["lack_of_fit_after"]["within_noise"]
    again = res["confirmation"]
    assert seeds[-1] == again["seed"] == tiny_study.seed + improve_module.CONFIRM_DRAW
    assert seeds.count(again["seed"]) == 1
    assert again["dof"] == 1 and again["misfit"] == pytest.approx(elsewhere ** 2, abs=0.01)
    assert again["within_noise"] == named
    assert res["answer"].startswith("missing effect: platen_friction (re-run") == named
    if not named:
        assert res["answer"] == "structure remains that no candidate explains"


def test_parameter_errors_are_the_inverse_information_with_the_knobs_free():
    from pipeline.loop.ranking import projector
    rng = np.random.default_rng(2)
    jac = rng.normal(size=(20, 5))                 # 2 parameters, 3 knobs
    se, corr = improve_module.parameter_errors(jac, 2)
    own = projector(jac[:, 2:]) @ jac[:, :2]
    cov = np.linalg.inv(own.T @ own)
    assert se == pytest.approx(np.sqrt(np.diag(cov)), rel=1e-10)
    assert corr[0, 1] == pytest.approx(cov[0, 1] / (se[0] * se[1]), rel=1e-10)
    se1, _ = improve_module.parameter_errors(jac[:, 1:], 1)
    assert se1[0] == pytest.approx(1.0 / np.linalg.norm(projector(jac[:, 2:]) @ jac[:, 1]))
    blind = jac.copy()
    blind[:, 1] = 0.0                              # a parameter the data do not see
    se_b, _ = improve_module.parameter_errors(blind, 2)
    assert np.isinf(se_b[1]) and np.isfinite(se_b[0])


@pytest.mark.parametrize("asked", [True, False])
def test_the_loop_draws_a_progress_line_only_when_asked(asked, monkeypatch):
    """diagnose and improve run their virtual tests through an Evaluator that
    hands run_cached a Progress factory (the line on stderr) when asked."""
    from pipeline.run import evaluator
    from pipeline.run.scheduler import Progress
    seen = []

    def run_cached(client, cache, tasks, progress=None):
        seen.append(progress)
        return {}, 0
    monkeypatch.setattr(evaluator, "run_cached", run_cached)
    evaluator.Evaluator(None, None, None, progress=asked).run({}, [])
    assert isinstance(seen[0](3), Progress) if asked else seen[0] is None


def test_the_fit_stays_inside_the_materials_the_engine_accepts(tiny_study, measurements,
                                                               monkeypatch):
    """Measurements that pull the bond friction angle far up: the fit may go as
    far as 89 deg in the steepest family, never beyond (the engine refuses such a
    material, and a refused material ended the whole fit)."""
    steepest = max(tiny_study.material[f]["friction_angle_deg"]
                   for f in ("mica_mica", "quartz_quartz", "mica_quartz"))
    phi0 = tiny_study.model().material.mica_mica.friction_angle_deg
    pull = -BEFORE / 5.0                   # a friction angle scale of e^5 would cancel
    seen = []

    def evaluate(ev, rows, variants):
        (label, model), = variants.items()
        m = model.material
        seen.append(max(getattr(m, f).friction_angle_deg
                        for f in ("mica_mica", "quartz_quartz", "mica_quartz")))
        scale = m.mica_mica.friction_angle_deg / phi0
        return _as_runs(label, MEASURED + BEFORE + pull * np.log(scale))
    monkeypatch.setattr(improve_module, "evaluate", evaluate)
    diagnosis = _diagnosis(0.3, np.zeros(3))
    diagnosis["knob_sensitivity"] = [pull.tolist()]
    res = improve_module.improve(tiny_study, measurements, "platen_friction", None, None,
                                 knobs=["friction_angle_scale"], diagnosis=diagnosis)
    assert max(seen) <= 89.0 and max(seen) > 0.99 * 89.0, seen
    assert res["knobs"]["friction_angle_scale"] == pytest.approx(89.0 / steepest, rel=1e-6)


def test_an_effect_found_in_the_scatter_keeps_the_size_the_scatter_implies(
        tiny_study, measurements, monkeypatch):
    """The means alone would size the friction at 0.4, but as a scatter moves
    the means as a knob does they cannot size such an effect: it stays at the
    scatter's 0.3 (with its error) and only the knob is fitted to the means,
    here taking up E's part of what is left."""
    helps = -BEFORE / 0.4
    calls = _written_model(monkeypatch, tiny_study, lambda f: f * helps)
    diagnosis = _diagnosis(0.9, helps)
    diagnosis["ranking"][0].update(verdict=EXPLAINS_SCATTER,
                                   scatter_value=0.3, scatter_se=0.05)
    res = improve_module.improve(tiny_study, measurements, "platen_friction", None, None,
                                 knobs=["emod_scale"], diagnosis=diagnosis)
    assert set(calls) == {0.3} and res["values"] == {"friction": 0.3}
    assert res["value_se"] == {"friction": 0.05}
    assert res["sized_by"] == "the scatter between specimens" and not res["kept_start"]
    # E's residual with the friction at 0.3 is -1.5 x 0.25, which log(emod_scale) x 30 cancels
    assert res["knobs"]["emod_scale"] == pytest.approx(np.exp(1.5 * 0.25 / 30.0), rel=1e-3)


@pytest.mark.parametrize("field, value, says", [
    ("packing_layout", "per_point", "the diagnosis ran the model's packings per_point, this "
                                    "study runs them shared"),
    ("model_seed", 977, "the diagnosis drew the model's packings from seed 977, this study "
                        "runs seed"),
])
def test_a_diagnosis_of_other_packings_is_refused(tiny_study, measurements, field, value,
                                                  says):
    """Its sensitivities and sigmas belong to packings this study does not run:
    refused before anything runs."""
    diagnosis = dict(_diagnosis(0.5, -BEFORE / 0.4), **{field: value})
    with pytest.raises(ValueError, match=says):
        improve_module.improve(tiny_study, measurements, "platen_friction", None, None,
                               knobs=["emod_scale"], diagnosis=diagnosis)


def _linear_se(signature):
    """The friction's standard error with the E knob free: the E row is the
    knob's alone, so the other two rows carry the size."""
    w = signature / SIGMA
    return 1.0 / np.hypot(w[0], w[2])


def test_on_a_linear_model_the_profile_interval_is_the_standard_error(
        tiny_study, measurements, monkeypatch):
    """Misfit quadratic in the friction: the re-runs at 2 standard errors
    rise by exactly 4, so the 68 % profile interval is the fit +- its s.e."""
    helps = -BEFORE / 0.4
    _written_model(monkeypatch, tiny_study, lambda f: f * helps)
    res = improve_module.improve(tiny_study, measurements, "platen_friction", None, None,
                                 knobs=["emod_scale"], diagnosis=_diagnosis(0.9, helps))
    se = _linear_se(helps)
    assert res["value_se"]["friction"] == pytest.approx(se, rel=1e-9)
    prof = res["profile"]
    assert prof["parameter"] == "friction" and prof["edges"] == ("rise", "rise")
    assert prof["interval"] == pytest.approx((0.4 - se, 0.4 + se), rel=1e-6)
    assert [r for v, r in prof["points"] if v != pytest.approx(0.4)] == \
        pytest.approx([4.0, 4.0], rel=1e-6)


def test_a_saturating_effect_is_bounded_below_only(tiny_study, measurements, monkeypatch):
    """Any friction above 0.2 cancels the misfit (the ends are locked): the
    secant signature of the trial at 0.5 gives a s.e. of 0.21, but the
    profile stays flat up to the end of the range, and it rises below: the
    data say 'at least', not a value."""
    def locked(friction):
        return -BEFORE * min(friction, 0.2) / 0.2
    _written_model(monkeypatch, tiny_study, locked)
    secant = -BEFORE / 0.5
    res = improve_module.improve(tiny_study, measurements, "platen_friction", None, None,
                                 knobs=["emod_scale"], diagnosis=_diagnosis(0.5, secant))
    se = _linear_se(secant)
    prof = res["profile"]
    assert prof["edges"] == ("rise", "range") and prof["interval"][1] == 1.0
    # the first probe below, at 0.5 - 2 s.e., leaves 1 - f / 0.2 of the misfit
    low = 0.5 - 2 * se
    rise = (1 - low / 0.2) ** 2 * float(np.sum((BEFORE / SIGMA)[[0, 2]] ** 2))
    assert rise > 1.0
    assert prof["interval"][0] == pytest.approx(0.5 - 2 * se / np.sqrt(rise), rel=1e-6)
    assert prof["interval"][0] < 0.5 - se
    # above, the knob's one linear step follows the secant the friction no longer
    # has (its run rose by 1.4): fitted by re-runs, the knob confirms the flat profile
    assert prof["refitted"] == pytest.approx([0.5 + 2 * se, 1.0])
    assert all(abs(r) < 1e-6 for v, r in prof["points"] if v > 0.5)


def test_no_profile_is_drawn_when_asked_for_none(tiny_study, measurements, monkeypatch):
    helps = -BEFORE / 0.4
    calls = _written_model(monkeypatch, tiny_study, lambda f: f * helps)
    res = improve_module.improve(tiny_study, measurements, "platen_friction", None, None,
                                 knobs=["emod_scale"], diagnosis=_diagnosis(0.9, helps),
                                 probes=0)
    assert res["profile"] is None and res["evaluations"] == len(set(calls))


def test_the_rerun_lack_of_fit_counts_what_was_fitted_and_the_sigmas_dof():
    from scipy import stats
    sigma = np.array([1.0, 2.0, 0.5, 1.0, 4.0, 1.0, 2.0, 1.0])
    r = 1.5 * sigma                                # misfit 18
    cov = np.diag(sigma ** 2)
    verdict = dict(sigma_dof=np.inf, level=0.01)
    known = improve_module.rerun_lack_of_fit(r, cov, verdict, 5)
    assert known["dof"] == 3 and known["misfit"] == pytest.approx(18.0)
    assert known["p_value"] == pytest.approx(stats.chi2.sf(18.0, 3), rel=1e-12)
    assert not known["within_noise"]               # p 4e-4
    estimated = improve_module.rerun_lack_of_fit(r, cov, dict(verdict, sigma_dof=12.0), 5)
    assert estimated["p_value"] == pytest.approx(stats.f.sf(6.0, 3, 12.0), rel=1e-12)
    # p 0.0074: beyond the noise at 1 %, within it at the 0.5 % the means get
    # beside a scatter test
    r12 = np.sqrt(12.0 / 8) * sigma
    assert not improve_module.rerun_lack_of_fit(r12, cov, verdict, 5)["within_noise"]
    assert improve_module.rerun_lack_of_fit(r12, cov, dict(verdict, level=0.005),
                                            5)["within_noise"]
    assert improve_module.rerun_lack_of_fit(r, cov, verdict, 8) is None


def test_shared_packings_correlate_the_residuals_of_one_test_and_quantity(tmp_path):
    """Two UCS peaks on the same packings, their model parts correlated by 0.5,
    and a Brazilian: the covariance carries rho sm_i sm_j between the peaks
    only, and a residual of (1, 1) at unit sigmas weighs 2 / (1 + rho s^2)."""
    path = tmp_path / "m.csv"
    path.write_text("test,angle_deg,confinement_mpa,quantity,value,std\n"
                    "ucs,0,0,peak_stress,60,\nucs,45,0,peak_stress,40,\n"
                    "brazilian,0,,tensile_strength,6.6,\n")
    rows = load_measurements(path)
    diagnosis = dict(sigma=[1.0, 1.0, 1.0],
                     points=[dict(sigma_model=0.8), dict(sigma_model=0.6), dict(sigma_model=0.5)],
                     verdict=dict(packing_correlation={"ucs peak_stress": 0.5}))
    cov = improve_module.residual_covariance(diagnosis, rows)
    assert cov == pytest.approx(np.array([[1.0, 0.24, 0.0], [0.24, 1.0, 0.0],
                                          [0.0, 0.0, 1.0]]), rel=1e-12)
    left = improve_module.rerun_lack_of_fit(np.array([1.0, 1.0, 0.0]), cov,
                                            dict(sigma_dof=np.inf, level=0.01), 1)
    assert left["misfit"] == pytest.approx(2.0 / 1.24, rel=1e-12)


def test_a_ratio_sized_in_its_logarithm_is_fitted_there(tiny_study, measurements,
                                                        monkeypatch):
    """A response linear in log(shear ratio) with the data at a shear ratio of
    0.2: the diagnosis' column is per unit of the logarithm, so the fit lands
    on 0.2 from a start at 0.6, and its standard error is the logarithm's
    times 0.2. (A secant per unit of the ratio from 1 to 0.6 would put the
    same misfit at 1 - 0.4 ln 0.2 / ln 0.6 = -0.26, outside the range.)"""
    per_log = -BEFORE / math.log(0.2)
    e0 = tiny_study.model().material.mica_mica.emod
    calls = []

    def evaluate(ev, rows, variants):
        (label, model), = variants.items()
        shear = model.effect_values().get("foliation_stiffness", {}).get("shear_ratio", 1.0)
        calls.append(shear)
        knob = np.log(model.material.mica_mica.emod / e0)
        return _as_runs(label, MEASURED + BEFORE + per_log * math.log(shear) + KNOB * knob)
    monkeypatch.setattr(improve_module, "evaluate", evaluate)
    diagnosis = _diagnosis(0.6, per_log)
    diagnosis["ranking"] = [dict(effect="foliation_stiffness", parameters=[
        dict(name="anisotropy_ratio", implied_value=1.0),
        dict(name="shear_ratio", implied_value=0.6)])]
    diagnosis["effect_sensitivity"] = {"foliation_stiffness": [[0.0] * 3, per_log.tolist()]}
    res = improve_module.improve(tiny_study, measurements, "foliation_stiffness", None, None,
                                 knobs=["emod_scale"], diagnosis=diagnosis, probes=0)
    assert calls[0] == pytest.approx(0.6)
    assert res["values"]["shear_ratio"] == pytest.approx(0.2, rel=0.01)
    assert res["weighted_rmse_after"] < 0.01 * res["weighted_rmse_before"]
    assert res["value_se"]["shear_ratio"] == pytest.approx(
        res["values"]["shear_ratio"] * _linear_se(per_log), rel=1e-6)


@pytest.mark.parametrize("sized, start", [(True, 0.6), (False, 1.0)])
def test_a_parameter_sized_but_not_scored_starts_at_its_size(tiny_study, measurements,
                                                             monkeypatch, sized, start):
    """A shear ratio the data pin down (sized) though it adds nothing
    significant to the score starts where the diagnosis sized it; one the
    data do not determine starts at its off-value."""
    per_log = -BEFORE / math.log(0.2)
    calls = []

    def evaluate(ev, rows, variants):
        (label, model), = variants.items()
        calls.append(model.effect_values().get("foliation_stiffness", {}).get("shear_ratio"))
        return _as_runs(label, MEASURED + BEFORE)
    monkeypatch.setattr(improve_module, "evaluate", evaluate)
    diagnosis = _diagnosis(0.6, per_log)
    diagnosis["ranking"] = [dict(effect="foliation_stiffness", parameters=[
        dict(name="anisotropy_ratio", implied_value=1.5, determined=True),
        dict(name="shear_ratio", implied_value=0.6, determined=False, sized=sized)])]
    diagnosis["effect_sensitivity"] = {"foliation_stiffness": [per_log.tolist()] * 2}
    improve_module.improve(tiny_study, measurements, "foliation_stiffness", None, None,
                           knobs=["emod_scale"], diagnosis=diagnosis, max_evals=1, probes=0)
    assert calls[0] == pytest.approx(start)


def test_where_the_response_changes_shape_the_search_by_re_runs_finds_the_best_fit(
        tiny_study, measurements, monkeypatch):
    """A response whose shape changes with the friction (its square moves the
    tensile strength against its first power) and no friction that fits
    every point: the fit on the secant signature stops where the secant says
    it is done, the search by re-runs at the friction where the weighted
    misfit, with the E knob re-fitted, is least."""
    before = np.array([9.0, -1.5, 3.0])
    u, w = np.array([-20.0, 0.0, 12.0]), np.array([-4.0, 0.0, -19.0])
    e0 = tiny_study.model().material.mica_mica.emod

    def response(f):
        return f * u + f * f * w

    def evaluate(ev, rows, variants):
        (label, model), = variants.items()
        friction = model.effect_values().get("platen_friction", {}).get("friction", 0.0)
        knob = np.log(model.material.mica_mica.emod / e0)
        return _as_runs(label, MEASURED + before + response(friction) + KNOB * knob)
    monkeypatch.setattr(improve_module, "evaluate", evaluate)
    grid = np.linspace(0.0, 1.0, 100001)
    left = (before[[0, 2]] + np.outer(grid, u[[0, 2]]) + np.outer(grid ** 2, w[[0, 2]]))
    misfit = np.sum((left / SIGMA[[0, 2]]) ** 2, axis=1)
    best = grid[np.argmin(misfit)]
    diagnosis = dict(_diagnosis(0.5, response(0.5) / 0.5), residual=before.tolist())

    def fit(**kw):
        return improve_module.improve(tiny_study, measurements, "platen_friction", None, None,
                                      knobs=["emod_scale"], diagnosis=diagnosis, probes=0, **kw)
    linear = fit(refine_evals=0)
    assert abs(linear["values"]["friction"] - best) > 0.1 and linear["refined"] is None
    res = fit()
    assert res["values"]["friction"] == pytest.approx(best, abs=0.01)
    # the search ran from the linear fit's best point, which left structure
    assert res["refined"]["weighted_rmse_linear"] >= linear["weighted_rmse_after"]
    assert not res["refined"]["lack_of_fit_linear"]["within_noise"]
    # the E knob takes its row; the other two keep the least misfit there is
    assert res["weighted_rmse_after"] == pytest.approx(np.sqrt(misfit.min() / 3), rel=0.01)
    assert res["refined"]["evaluations"] <= improve_module.EVALS + POLISH


class _Linear:
    """Knobs whose residuals are linear in them, columns ``jac``."""

    def __init__(self, jac):
        self.jac = jac

    def at(self, r):
        return self.jac

    def step(self, r):
        return -np.linalg.pinv(self.jac) @ r


def test_a_search_trial_that_gives_no_value_scores_worst_and_breaks_nothing():
    """A run that gave no value (NaN) is the worst trial there is; the search
    ends at the best finite one, its knobs re-fitted to it."""
    from pipeline.loop.refine import search
    knob = np.array([[1.0], [0.0], [0.0]])

    def fun(x):
        if x[0] > 0.6:
            return np.full(3, np.nan)
        return np.array([x[1] + 2.0, x[0] - 0.5, 0.0])
    x = search(fun, np.array([0.2, 0.0]), _Linear(knob), 1, np.array([0.0, -5.0]),
               np.array([1.0, 5.0]))
    assert x[0] == pytest.approx(0.5, abs=0.02) and x[1] == pytest.approx(-2.0)


def _proportional(s, k):
    """Moduli E* k g(s) at three angles (an effect that lowers them most at
    45 deg), a strength h(s) the stiffness knob k leaves alone."""
    return np.array([30.0 * k * (1 - 0.6 * s), 28.0 * k * (1 - 0.7 * s),
                     60.0 * k * (1 - 0.5 * s), 60.0 * (1 - 0.3 * s)])


def test_the_stiffness_knob_acts_on_a_modulus_in_proportion_to_it():
    """With the effect at s = 0.9 the moduli are 0.37-0.55 of the base's:
    the knob's signature there is the run's modulus (d E / d ln k = E), not
    the base's, and one step on the logarithms re-fits k exactly (2.5 from
    1), where a linear step on the base's signature leaves every modulus
    20 % short."""
    from pipeline.loop.refine import Knobs
    sigma = np.array([1.0, 1.0, 2.0, 1.5])
    base = _proportional(0.0, 1.0)
    measured = _proportional(0.9, 2.5)
    jac = np.array([[30.0], [28.0], [60.0], [0.0]]) / sigma[:, None]
    knobs = Knobs(jac, base, measured, sigma)
    r = (_proportional(0.9, 1.0) - measured) / sigma
    at_run = np.append(_proportional(0.9, 1.0)[:3], 0.0) / sigma
    assert knobs.at(r)[:, 0] == pytest.approx(at_run, rel=1e-12)
    assert knobs.step(r) == pytest.approx([math.log(2.5)], rel=1e-12)
    # a linear step on the base's signature: k 2.0, every modulus 20 % short
    linear = -np.linalg.pinv(jac) @ r
    short = _proportional(0.9, math.exp(linear[0]))[:3] / measured[:3] - 1.0
    assert short == pytest.approx([-0.1977] * 3, abs=1e-3)
    # a row with no positive value is weighed linearly, as a knob's column says
    r_neg = r.copy()
    r_neg[3] = -measured[3] / sigma[3] - 1.0
    assert np.isfinite(knobs.step(r_neg)).all()
    assert knobs.at(r_neg)[3, 0] == 0.0


def test_the_search_re_fits_the_stiffness_knob_where_the_effect_left_the_moduli():
    """Measurements at s = 0.8, k = 2.2; the search starts at s = 0.4, k = 1:
    the strength row sizes s, the moduli's shape agrees, and the final run's
    knob lands on 2.2 from one step."""
    from pipeline.loop.refine import Knobs, search
    sigma = np.array([1.0, 1.0, 2.0, 1.5])
    measured = _proportional(0.8, 2.2)
    jac = np.array([[30.0], [28.0], [60.0], [0.0]]) / sigma[:, None]
    knobs = Knobs(jac, _proportional(0.0, 1.0), measured, sigma)

    def fun(x):
        return (_proportional(x[0], math.exp(x[1])) - measured) / sigma
    x = search(fun, np.array([0.4, 0.0]), knobs, 1, np.array([0.0, -5.0]),
               np.array([1.0, 5.0]))
    assert x[0] == pytest.approx(0.8, abs=0.02)
    assert math.exp(x[1]) == pytest.approx(2.2, rel=0.02)
    rmse = [float(np.sqrt(np.mean(fun(y) ** 2))) for y in (np.array([0.4, 0.0]), x)]
    assert rmse[1] < 0.02 * rmse[0]                # 10.6 -> 0.11


def _strength_knob(s, k, t):
    """_proportional's rows with the strength times 0.4 + 0.6 t^2: a knob t
    whose elasticity on it changes with its value, as the friction knobs' on
    a peak stress does."""
    out = _proportional(s, k)
    out[3] *= 0.4 + 0.6 * t * t
    return out


def test_the_knobs_are_fitted_by_re_runs_where_a_value_is_no_power_of_them():
    """Measurements at s = 0.8, k = 2.2, t = 0.5, the effect found (s = 0.8)
    and the knobs at 1. The one step on the logarithms that ends a search
    takes the strength as a power of t (its elasticity at the base, 1.2) and
    leaves it 13 % high, the moduli right; the re-runs that follow close most
    of that, and leave s and the moduli as they were."""
    from pipeline.loop.refine import Knobs, polish
    sigma = np.array([1.0, 1.0, 2.0, 1.5])
    measured = _strength_knob(0.8, 2.2, 0.5)
    jac = np.array([[30.0, 0.0], [28.0, 0.0], [60.0, 0.0], [0.0, 72.0]]) / sigma[:, None]
    knobs = Knobs(jac, _strength_knob(0.0, 1.0, 1.0), measured, sigma)
    runs = []

    def fun(x):
        runs.append(x.copy())
        return (_strength_knob(x[0], math.exp(x[1]), math.exp(x[2])) - measured) / sigma
    x = np.array([0.8, 0.0, 0.0])
    x[1:] += knobs.step(fun(x))
    stepped = fun(x)
    assert stepped[:3] == pytest.approx(0.0, abs=1e-9)
    assert stepped[3] * sigma[3] / measured[3] == pytest.approx(0.13, abs=0.01)
    n0 = len(runs)
    y = polish(fun, x, knobs, 1, np.array([0.0, -5.0, -5.0]), np.array([1.0, 5.0, 5.0]))
    # the Jacobian asks for the run it is taken at again: improve's runs are cached
    assert len({tuple(r) for r in runs[n0:]}) <= POLISH
    assert y[0] == x[0]
    polished = fun(y)
    assert abs(polished[3]) < 0.2 * abs(stepped[3])
    assert polished[:3] == pytest.approx(0.0, abs=0.01)
    assert math.exp(y[2]) == pytest.approx(0.5, rel=0.03)


def test_the_knobs_polish_leaves_a_point_whose_run_gave_no_value():
    from pipeline.loop.refine import polish
    x = np.array([0.3, 0.1])
    y = polish(lambda z: np.full(3, np.nan), x, None, 1, np.array([0.0, -1.0]),
               np.array([1.0, 1.0]))
    assert y is x
