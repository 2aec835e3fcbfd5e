"""What to measure next (pipeline.loop.plan) on diagnoses with analytic
sensitivities: interpolation along angle and envelope, the standard error a
test adds, and the test that separates two candidates."""
import math

import numpy as np
import pytest

from pipeline.loop.plan import next_tests
from pipeline.loop.plan_points import candidates, predicted_row
from pipeline.report.diagnosis_text import next_tests_lines


def _point(test, angle, conf, quantity, model):
    return dict(test=test, angle_deg=float(angle), confinement_mpa=float(conf),
                quantity=quantity, model=float(model))


def _diagnosis(points, effects, residual, sigma=None, knobs=(), second_p=1.0,
               verdict="missing effect: the first"):
    n = len(points)
    ranking = [dict(effect=name, determined=[True], p_value=p, indistinct=[], aliased=False,
                    verdict="explains the misfit", parameters=[dict(name=f"{name}_size")])
               for name, p in zip(effects, (1e-6, second_p, 1.0))]
    return dict(verdict=dict(verdict=verdict), points=points, ranking=ranking,
                residual=list(residual),
                sigma=list(sigma if sigma is not None else np.ones(n)),
                knob_sensitivity=[list(k) for k in knobs],
                effect_sensitivity={name: [list(col)] for name, col in effects.items()})


def test_sensitivities_interpolate_in_angle_and_along_the_envelope():
    points = [_point("ucs", 0, 0, "peak_stress", 100), _point("ucs", 60, 0, "peak_stress", 160),
              _point("triaxial", 0, 4, "peak_stress", 140),
              _point("triaxial", 60, 4, "peak_stress", 220)]
    vectors = [np.array([p["model"]]) for p in points]
    assert predicted_row(points, vectors, "ucs", 30, 0.0, "peak_stress")[0] == 130.0
    # linear in sigma_3 at 30 deg: 130 at 0 MPa, 180 at 4 MPa -> 230 at 8 MPa
    assert predicted_row(points, vectors, "triaxial", 30, 8.0, "peak_stress")[0] == \
        pytest.approx(230.0, rel=1e-12)
    # not bracketed: beyond the angles measured, or beyond twice the confinement
    assert predicted_row(points, vectors, "ucs", 75, 0.0, "peak_stress") is None
    assert predicted_row(points, vectors, "triaxial", 30, 8.5, "peak_stress") is None


def test_only_new_points_are_candidates():
    points = [_point("ucs", 0, 0, "peak_stress", 100), _point("ucs", 90, 0, "peak_stress", 90)]
    found = candidates(points)
    assert ("ucs", 0.0, 0.0, 2.0) not in found and ("ucs", 45.0, 0.0, 2.0) in found
    # a short specimen at a measured angle is new
    assert ("ucs", 0.0, 0.0, 1.0) in found
    assert all(t == "ucs" for t, _, _, _ in found)


def test_a_test_adds_its_quantities_information_to_the_size():
    """One effect with a unit signature everywhere, unit sigmas, no knobs: n
    points give a standard error 1 / sqrt(n); a UCS test brings its peak and
    its modulus, 1 / sqrt(n + 2)."""
    points = [_point("ucs", a, 0, q, 50) for a in (0, 90)
              for q in ("peak_stress", "youngs_modulus")]
    plan = next_tests(_diagnosis(points, {"soft": np.ones(4)}, np.zeros(4)))
    assert plan["criterion"] == "shrink the standard error of soft"
    best = plan["tests"][0]
    assert best["test"] == "ucs" and best["quantities"] == ["peak_stress", "youngs_modulus"]
    assert best["se_before"] == pytest.approx(0.5, rel=1e-9)
    assert best["se_after"] == pytest.approx(1 / math.sqrt(6), rel=1e-9)


def test_the_test_that_separates_two_candidates_is_where_their_predictions_part():
    """Two effects that both fit UCS and 4 MPa peaks at 0 and 90 deg: one
    shifts the envelope (same change at every confinement), the other tilts
    it (changes the triaxial peak twice as much). At 8 MPa they predict 1 x
    and 3 x their size: the highest confinement separates them most."""
    points = [_point(t, a, c, "peak_stress", 100) for a in (0, 90)
              for t, c in (("ucs", 0), ("triaxial", 4))]
    shift, tilt = np.ones(4), np.array([1.0, 2.0, 1.0, 2.0])
    residual = -0.5 * (shift + tilt)        # halfway between the two
    plan = next_tests(_diagnosis(points, {"shift": shift, "tilt": tilt}, residual,
                                 second_p=1e-4))
    assert plan["criterion"] == "separate shift from tilt"
    best = plan["tests"][0]
    assert (best["test"], best["confinement_mpa"]) == ("triaxial", 8.0)
    # each fitted alone by least squares: shift 1.25, tilt 0.8 -> 1.25 vs 2.4 at
    # 8 MPa, with the points' unit sigma
    assert best["separation"] == pytest.approx((1.25 - 3 * 0.8) ** 2, rel=1e-9)


def test_sensitivities_run_at_a_candidate_replace_the_interpolation():
    """A signature that peaks between the measured angles (a plane of
    weakness) is invisible to interpolation; run there, it leads."""
    points = [_point("ucs", a, 0, "peak_stress", 50) for a in (0, 90)]
    diag = _diagnosis(points, {"weak": np.array([0.1, 0.1])}, np.zeros(2))
    # model value, relative sigma, the effect's column: 10 x the signature at 60 deg
    computed = {("ucs", 30.0, 0.0, 2.0): [("peak_stress", np.array([50.0, 0.02, 0.1]))],
                ("ucs", 60.0, 0.0, 2.0): [("peak_stress", np.array([50.0, 0.02, 1.0]))]}
    plan = next_tests(diag, computed=computed)
    assert plan["sensitivities"] == "computed"
    assert [t["angle_deg"] for t in plan["tests"]] == [60.0, 30.0]
    # sigma 0.02 x 50 = 1: information 2 x 0.01 + 1
    assert plan["tests"][0]["se_after"] == pytest.approx(1 / math.sqrt(1.02), rel=1e-9)


def test_when_nothing_is_missing_the_test_that_sharpens_every_candidate_leads():
    """Three candidates, none significant: one acts on the UCS peak, two on the
    Brazilian strength. The gain is the mean log ratio of their standard
    errors: a Brazilian test sharpens two of them, a UCS test one."""
    points = [_point("ucs", a, 0, "peak_stress", 50) for a in (0, 90)] + \
        [_point("brazilian", a, math.nan, "tensile_strength", 5) for a in (0, 90)]
    effects = {"a": np.array([1.0, 1.0, 0, 0]), "b": np.array([0, 0, 1.0, 1.0]),
               "c": np.array([0, 0, 0.5, 0.5])}
    plan = next_tests(_diagnosis(points, effects, np.zeros(4),
                                 verdict="nothing is missing at this noise level"), shown=50)
    assert plan["criterion"] == "sharpen the sizes of a, b, c"
    best = plan["tests"][0]
    assert best["test"] == "brazilian"
    # unit sigmas: a candidate the test sees gains a third point to its two,
    # sqrt(3/2) in s.e.; the third candidate gains nothing
    assert best["gain"] == pytest.approx(2 / 3 * 0.5 * math.log(1.5), rel=1e-9)
    ucs = next(t for t in plan["tests"] if t["test"] == "ucs")
    assert ucs["gain"] == pytest.approx(1 / 3 * 0.5 * math.log(1.5), rel=1e-9)


def test_a_short_specimen_is_offered_where_end_friction_hides_in_the_strength():
    """A friction at the platens raises a standard UCS peak almost as a
    stronger rock does (nearly the strength knob's column): the standard
    specimens hardly size it, and one more standard test adds nothing. On a
    specimen as high as wide it raises the peak three times as much as the
    knob does: that test sizes it, and ranks first."""
    points = [_point("ucs", a, 0, "peak_stress", 100) for a in (0, 90)]
    strength, friction = np.array([[1.0, 1.0]]), np.array([1.0, 1.1])
    diag = _diagnosis(points, {"friction": friction}, np.zeros(2), knobs=strength)
    # model value, relative sigma, the knob's and the effect's columns
    computed = {("ucs", 45.0, 0.0, 2.0): [("peak_stress", np.array([100.0, 0.01, 1.0, 1.05]))],
                ("ucs", 45.0, 0.0, 1.0): [("peak_stress", np.array([110.0, 0.01, 1.0, 3.0]))]}
    plan = next_tests(diag, computed=computed)
    # unit sigmas (1 % of 100; 1.1 on the short one): the two columns' 2 x 2
    # information, det 0.01 -> s.e. sqrt(2 / 0.01); with the standard test
    # still sqrt(3 / 0.015), no gain: not offered; with the short one
    # sqrt(2.83 / 6.30)
    (short,) = plan["tests"]
    assert plan["offered"] == 2
    assert (short["test"], short["slenderness"]) == ("ucs", 1.0)
    assert short["se_before"] == pytest.approx(math.sqrt(200.0), rel=1e-6)
    info = np.array([[2.0, 2.1], [2.1, 2.21]]) + np.outer([1 / 1.1, 3 / 1.1], [1 / 1.1, 3 / 1.1])
    assert short["se_after"] == pytest.approx(math.sqrt(np.linalg.inv(info)[1, 1]), rel=1e-9)


def test_an_effect_the_knobs_mimic_exactly_has_no_size_until_a_test_tells_them_apart():
    """An effect whose signature is twice the strength knob's at every
    measured point: no size can come from these data (inf, where a
    pseudo-inverse would give a finite one). A standard test with the same
    ratio adds nothing; a short specimen, where the effect acts three times
    as strongly as the knob, makes the size determinable and ranks first."""
    points = [_point("ucs", a, 0, "peak_stress", 100) for a in (0, 90)]
    diag = _diagnosis(points, {"friction": np.array([2.0, 2.0])}, np.zeros(2),
                      knobs=np.array([[1.0, 1.0]]))
    computed = {("ucs", 45.0, 0.0, 2.0): [("peak_stress", np.array([100.0, 0.01, 1.0, 2.0]))],
                ("ucs", 45.0, 0.0, 1.0): [("peak_stress", np.array([100.0, 0.01, 1.0, 3.0]))]}
    plan = next_tests(diag, computed=computed)
    # the standard test leaves the size undetermined: not offered
    (short,) = plan["tests"]
    assert plan["offered"] == 2
    assert short["slenderness"] == 1.0 and short["se_before"] == math.inf
    # unit sigmas: information [[3, 7], [7, 17]], det 2 -> s.e. sqrt(3 / 2)
    assert short["se_after"] == pytest.approx(math.sqrt(1.5), rel=1e-9)


def test_an_undecided_suspect_is_decided_where_the_knobs_cannot_absorb_its_signature():
    """Nothing is missing, but the leading candidate is significant on its
    own. Its size (2) is fitted with a strength knob on two UCS peaks
    (signature 1 and 0.5): with unit sigmas re-calibration leaves 0.125 of its
    information, a lack of fit of 4 x 0.125 = 0.5. A test whose signature is
    the mean of the measured ones adds nothing the knob cannot absorb, and is
    not offered; one with a signature of 3 leaves 3.5, a lack of fit of 14:
    it rises by 13.5."""
    points = [_point("ucs", a, 0, "peak_stress", 100) for a in (0, 90)]
    signature = np.array([1.0, 0.5])
    diag = _diagnosis(points, {"suspect": signature}, -2.0 * signature,
                      knobs=np.array([[1.0, 1.0]]),
                      verdict="nothing is missing at this noise level")
    diag["verdict"]["leading"] = "suspect"
    computed = {("ucs", 45.0, 0.0, 2.0): [("peak_stress", np.array([100.0, 0.01, 1.0, 0.75]))],
                ("ucs", 45.0, 0.0, 1.0): [("peak_stress", np.array([100.0, 0.01, 1.0, 3.0]))]}
    plan = next_tests(diag, computed=computed)
    assert plan["criterion"].startswith("raise the lack of fit most if suspect is real")
    (short,) = plan["tests"]
    assert plan["offered"] == 2
    assert short["slenderness"] == 1.0
    assert short["lack_of_fit_rise"] == pytest.approx(13.5, rel=1e-9)


def test_when_no_new_test_adds_anything_the_plan_is_empty_and_says_why():
    """The signature is in the modulus at every UCS angle, all measured; the
    only new points are biaxial peaks, where the effect does nothing and the
    one knob, a strength, is already held: no test is recommended, and the
    report says what is left."""
    angles = range(0, 91, 15)
    points = ([_point("ucs", a, 0, "youngs_modulus", 30) for a in angles]
              + [_point("ucs", a, 0, "peak_stress", 60) for a in angles]
              + [_point("triaxial", 0, 4, "peak_stress", 100)])
    signature = np.concatenate([np.linspace(0.0, 1.0, len(angles)), np.zeros(len(angles) + 1)])
    diag = _diagnosis(points, {"suspect": signature}, -2.0 * signature,
                      knobs=[np.concatenate([np.zeros(len(angles)), np.ones(len(angles) + 1)])],
                      verdict="nothing is missing at this noise level")
    diag["verdict"]["leading"] = "suspect"
    plan = next_tests(diag, confinements=(4.0, 8.0))
    assert plan["tests"] == [] and plan["offered"] > 0
    text = "\n".join(next_tests_lines(plan))
    assert f"{plan['offered']} test point{'s' * (plan['offered'] != 1)} not yet measured" in text
    assert "none adds a tenth of a chi-square" in text


def _split(points, lab_var, specimens=1, packings=2):
    """Points whose unit sigma is ``lab_var`` measurement, the rest the model's."""
    return [dict(q, sigma_measured=math.sqrt(lab_var), sigma_model=math.sqrt(1 - lab_var),
                 specimens=specimens, packings=packings) for q in points]


@pytest.mark.parametrize("lab_var", [0.81, 0.19])
def test_more_specimens_where_the_lab_limits_more_packings_where_the_model_does(lab_var):
    """Modulus measured at 0/30/60/90 deg, signature 0/1/2/1, size 0.5, unit
    sigmas, no knobs: the lack of fit a real effect would add is 0.25 x the
    information added. Three more specimens at 60 deg add 4 / v - 4 (v the
    variance left); the model on twice its packings 6 / v' - 6; a new point
    at 45 deg (signature 1.5, measured like the others) 2.25 / 1."""
    angles = (0, 30, 60, 90)
    signature = np.array([0.0, 1.0, 2.0, 1.0])
    points = _split([_point("ucs", a, 0, "youngs_modulus", 30) for a in angles], lab_var)
    diag = _diagnosis(points, {"suspect": signature}, -0.5 * signature,
                      verdict="nothing is missing at this noise level")
    diag["verdict"]["leading"] = "suspect"
    plan = next_tests(diag, shown=20)
    model_var = 1 - lab_var
    rise = {(t["kind"], t["angle_deg"]): t["lack_of_fit_rise"] for t in plan["tests"]}
    at_60 = 0.25 * 4 * (1 / (model_var + lab_var / 4) - 1)
    twice = 0.25 * 6 * (1 / (lab_var + model_var / 2) - 1)
    assert rise[("specimens", 60.0)] == pytest.approx(at_60, rel=1e-9)
    assert rise[("packings", None)] == pytest.approx(twice, rel=1e-9)
    assert rise[("new", 45.0)] == pytest.approx(0.25 * 2.25, rel=1e-9)
    # 0 deg carries no signature: more specimens there add nothing
    assert ("specimens", 0.0) not in rise
    first = plan["tests"][0]
    assert (first["kind"], first["angle_deg"]) == (
        ("specimens", 60.0) if lab_var > 0.5 else ("packings", None))
    assert first["se_after"] == pytest.approx(1 / math.sqrt(6 + first["lack_of_fit_rise"] / 0.25))
    assert plan["model_share"] == pytest.approx(model_var)
    text = "\n".join(next_tests_lines(plan))
    assert "3 more specimens, UCS at 60 deg" in text
    assert "the model on 4 packings per point" in text
    assert f"{100 * model_var:.0f} % of the residuals' variance" in text


@pytest.mark.parametrize("determined, rival, pinned", [
    ([True, False], None, False), ([True, True], None, False),
    ([True, False], None, True),
    ([True, False], "implied size outside the effect's range", False),
    ([True, False], "explains the misfit", False)])
def test_a_named_effects_undetermined_parameter_is_sized_where_it_acts_most(determined, rival,
                                                                            pinned):
    """A plane of weakness named, its strength acting on every peak (unit
    signature), its friction in proportion to the confinement (a per 4 MPa):
    UCS and 4 MPa peaks at 0 and 90 deg give the friction se 1 / a with the
    strength free. Undetermined, the plan sizes the friction: a 8 MPa test
    (1, 2a) gives se sqrt(5 / 14) / a, more than any other candidate.
    Determined, it shrinks the strength's se as before, with the friction
    free: 4 MPa peaks leave it 1 / sqrt(2). A significant second candidate
    whose size lies outside its range is no rival to separate from; one that
    explains the misfit is. A parameter left out of the score that the data
    pin down all the same (ranking.sized) needs no sizing."""
    a = 0.5
    points = [_point(t, angle, c, "peak_stress", 100) for t, c in (("ucs", 0), ("triaxial", 4))
              for angle in (0, 90)]
    friction = np.array([0.0, 0.0, a, a])
    ranking = [dict(effect="bedding", determined=determined, sized=[True, pinned],
                    p_value=1e-6, indistinct=[],
                    aliased=False, verdict="explains the misfit",
                    parameters=[dict(name="strength_ratio"), dict(name="joint_friction")])]
    effects = {"bedding": [list(np.ones(4)), list(friction)]}
    if rival:
        ranking.append(dict(effect="stiff", determined=[True], p_value=1e-3, indistinct=[],
                            aliased=False, verdict=rival, parameters=[dict(name="ratio")]))
        effects["stiff"] = [[1.0, -1.0, 1.0, -1.0]]
    diagnosis = dict(
        verdict=dict(verdict="missing effect: bedding", effect="bedding"), points=points,
        ranking=ranking, residual=[0.0] * 4, sigma=[1.0] * 4, knob_sensitivity=[],
        effect_sensitivity=effects)
    plan = next_tests(diagnosis, shown=50)
    best = plan["tests"][0] if plan["tests"] else None
    if rival == "explains the misfit":
        assert plan["criterion"] == "separate bedding from stiff" and plan["sized"] is None
    elif not all(determined) and not pinned:
        assert plan["criterion"] == ("size bedding's joint_friction, which these data do "
                                     "not determine")
        assert plan["sized"] == best["parameter"] == "joint_friction"
        assert (best["test"], best["confinement_mpa"]) == ("triaxial", 8.0)
        assert best["se_before"] == pytest.approx(1 / a, rel=1e-9)
        assert best["se_after"] == pytest.approx(math.sqrt(5 / 14) / a, rel=1e-9)
        assert all(t["se_after"] >= best["se_after"] * (1 - 1e-12) for t in plan["tests"])
    else:
        assert plan["criterion"] == "shrink the standard error of bedding"
        assert best["parameter"] == "strength_ratio" and plan["sized"] is None
        assert best["se_before"] == pytest.approx(1 / math.sqrt(2), rel=1e-9)


def test_a_test_beyond_the_confinements_measured_has_its_tests_pooled_relative_sigma():
    """UCS peaks of 60 MPa and 4 MPa peaks of 100 MPa, each +- 1 MPa, a unit
    signature: the relative sigma falls from 1/60 to 1/100 with the
    confinement, and extrapolated would run to 1/300 at 8 MPa. The triaxial
    tests' pooled 1/100 of the 140 MPa extrapolated there is 1.4 MPa, so the
    test adds 1 / 1.4^2 to the information of 4."""
    points = [_point(t, angle, c, "peak_stress", m)
              for t, c, m in (("ucs", 0, 60), ("triaxial", 4, 100)) for angle in (0, 90)]
    plan = next_tests(_diagnosis(points, {"soft": np.ones(4)}, np.zeros(4)), shown=50)
    at8 = next(t for t in plan["tests"] if t["test"] == "triaxial" and t["angle_deg"] == 0
               and t["confinement_mpa"] == 8.0)
    assert at8["se_after"] == pytest.approx(1 / math.sqrt(4 + 1 / 1.4 ** 2), rel=1e-9)
