"""The scatter between specimens against the model's between packings
(pipeline.loop.scatter): the F test, the measurement error it allows for,
and the size of an effect whose trial adds scatter."""
import math

import numpy as np
import pytest
from scipy import stats

from pipeline.loop.scatter import implied_size, scatter_test, with_scatter

UCS = ("ucs", "peak_stress")


def _points(n=4, value=100.0):
    return [UCS] * n, np.full(n, value)


def test_the_rock_scattering_as_the_model_does_is_an_f_ratio_of_one():
    keys, v = _points()
    rock = (v, np.full(4, 5.0), [3] * 4)           # 5 % between specimens, 8 dof
    model = (v, np.full(4, 5.0), [3] * 4)          # 5 % between packings, 8 dof
    t = scatter_test(keys, rock, model, [math.nan] * 4)
    q = t["per_quantity"]["ucs peak_stress"]
    assert q["ratio"] == pytest.approx(1.0, rel=1e-12)
    # the median of F(8, 8): no evidence either way
    assert q["p_value"] == pytest.approx(1.0, abs=0.03)


@pytest.mark.parametrize("rock_pct, direction", [(7.5, "more"), (3.0, "less")])
def test_the_scatter_test_is_two_sided_f(rock_pct, direction):
    """Without measurement error the null is F(8, 8) exactly: p is twice its
    tail beyond the ratio, on the side the ratio lies (the simulated p within
    its 4,000 draws' error); a rock scattering less than the model misfits too."""
    keys, v = _points()
    t = scatter_test(keys, (v, np.full(4, rock_pct), [3] * 4), (v, np.full(4, 5.0), [3] * 4),
                     [math.nan] * 4)
    q = t["per_quantity"]["ucs peak_stress"]
    ratio = (rock_pct / 5.0) ** 2
    tail = stats.f.sf(ratio, 8, 8) if direction == "more" else stats.f.cdf(ratio, 8, 8)
    assert q["ratio"] == pytest.approx(ratio, rel=1e-12) and q["direction"] == direction
    assert q["p_value"] == pytest.approx(2 * tail, abs=0.03) and q["p_value"] < 0.3


def test_the_specimens_own_measurement_error_is_expected_in_their_scatter():
    """3 % measurement noise on top of 4 % packing scatter: 5 % between
    specimens is what the model predicts, not an excess."""
    keys, v = _points()
    t = scatter_test(keys, (v, np.full(4, 5.0), [3] * 4), (v, np.full(4, 4.0), [3] * 4),
                     [3.0] * 4)
    assert t["per_quantity"]["ucs peak_stress"]["ratio"] == pytest.approx(1.0, rel=1e-12)


def _sized(rock_pct, model_pct, trial_pct):
    """implied_size of a trial at cov 0.5 from the off-value, every point alike."""
    keys, v = _points()
    t = scatter_test(keys, (v, np.full(4, rock_pct), [3] * 4),
                     (v, np.full(4, model_pct), [3] * 4), [math.nan] * 4)
    return implied_size(t, keys, (v, np.full(4, trial_pct), [3] * 4), 0.5)


@pytest.mark.parametrize("rock, model, trial, share", [
    (6.0, 4.0, 8.0, (36 - 16) / (64 - 16)),    # an excess, from a trial that adds scatter
    (6.0, 8.0, 4.0, (64 - 36) / (64 - 16)),    # a shortfall, from one that removes it
])
def test_an_effect_that_changes_scatter_is_sized_by_the_rocks_difference(rock, model, trial,
                                                                         share):
    """The rock's variance differs from the model's by ``share`` of what the
    trial at cov 0.5 changes, so cov = 0.5 sqrt(share)."""
    change, se = _sized(rock, model, trial)
    assert change == pytest.approx(0.5 * math.sqrt(share), rel=1e-9)
    assert 0 < se < change


def test_a_trial_on_other_packings_gains_from_its_own_reference():
    """The rock (6 %) against a model drawn on packings of its own (4 %); the
    trial (8 %) ran on the study's packings, whose base scatters 5 %. Its
    gain is 64 - 25 against the same packings, so the share is
    (36 - 16) / (64 - 25), not the (36 - 16) / (64 - 16) of the test's model."""
    keys, v = _points()
    t = scatter_test(keys, (v, np.full(4, 6.0), [3] * 4), (v, np.full(4, 4.0), [3] * 4),
                     [math.nan] * 4)
    change, _ = implied_size(t, keys, (v, np.full(4, 8.0), [3] * 4), 0.5,
                             reference=(v, np.full(4, 5.0), [3] * 4))
    assert change == pytest.approx(0.5 * math.sqrt((36 - 16) / (64 - 25)), rel=1e-9)


def test_a_trial_that_changes_no_scatter_or_the_wrong_way_sizes_nothing():
    # no change at all: no size
    assert _sized(6.0, 4.0, 4.0) == (math.nan, math.inf)
    # a trial that adds scatter cannot explain a rock that scatters less
    change, se = _sized(6.0, 8.0, 10.0)
    assert change == 0.0 and se == math.inf


def test_excess_scatter_alone_names_the_effect_that_explains_it():
    verdict = dict(verdict="nothing is missing at this noise level", effect=None)
    ranking = [dict(effect="weak_bedding", verdict="not supported"),
               dict(effect="strength_scatter", verdict="not supported")]
    test = dict(p_value=1e-4)
    sizes = {"weak_bedding": (math.nan, math.inf), "strength_scatter": (0.3, 0.05)}
    v, r = with_scatter(verdict, ranking, test, sizes,
                        {"weak_bedding": (-0.95, 0), "strength_scatter": (0, 1)}, 0.01)
    assert v["verdict"] == "missing effect: strength_scatter"
    assert r[0]["effect"] == "strength_scatter" and r[0]["scatter_change"] == 0.3
    # at alpha / 2 = 0.005, p = 0.008 is not enough
    v, _ = with_scatter(verdict, ranking, dict(p_value=0.008), sizes,
                        {"weak_bedding": (-0.95, 0), "strength_scatter": (0, 1)}, 0.01)
    assert v["verdict"].startswith("nothing is missing")


def test_a_scatter_no_trial_moves_the_right_way_is_structure_remains():
    """Specimens scattering less than the model, and every candidate's trial
    adding scatter: each size is 0 +- inf, none explains it, and no effect is
    named."""
    verdict = dict(verdict="nothing is missing at this noise level", effect=None)
    ranking = [dict(effect="strength_scatter", verdict="not supported")]
    v, r = with_scatter(verdict, ranking, dict(p_value=1e-4),
                        {"strength_scatter": (0.0, math.inf)},
                        {"strength_scatter": (0, 1)}, 0.01)
    assert v["verdict"] == "structure remains that no candidate explains"
    assert v["effect"] is None and r[0]["verdict"] == "not supported"
