"""The profile interval (pipeline.loop.profile) on residuals written down: a
linear model with a correlated knob, one whose re-runs fail, one bounded by
its range."""
import math

import numpy as np
import pytest

from pipeline.loop.profile import profile
from pipeline.report.diagnosis_text import profile_text

JAC = 10 * np.array([[1.0, 1.0], [2.0, 1.0], [1.0, 0.0], [0.5, 2.0]])   # size, knob
TRUTH = np.array([0.3, 0.1])
LO, HI = np.array([0.0, -1.0]), np.array([1.0, 1.0])
FREE = np.ones(2, bool)


def _linear(x):
    return JAC @ (np.clip(x, LO, HI) - TRUTH)


def _se():
    cov = np.linalg.inv(JAC.T @ JAC)
    return math.sqrt(cov[0, 0])


def test_a_linear_model_with_a_correlated_knob_gives_the_standard_error():
    """The knob re-fitted at each probe: the misfit rises by (d / s.e.)^2, 4
    at 2 s.e., so each edge lies 1 s.e. from the fit."""
    se = _se()
    prof = profile(_linear, TRUTH.copy(), JAC, FREE, LO, HI, se)
    assert prof["edges"] == ("rise", "rise")
    assert prof["interval"] == pytest.approx((0.3 - se, 0.3 + se), rel=1e-9)
    rises = [r for v, r in prof["points"] if v != 0.3]
    assert rises == pytest.approx([4.0, 4.0], rel=1e-9)


def test_the_range_ends_a_side_where_the_misfit_stays_flat():
    """A fit at 0.05 (its s.e. 0.053) probed with steps of 2 x 0.02: the
    misfit rises by 0.57 at 0.01 and by 0.9 at 0, where the range ends."""
    x = np.array([0.05, 0.1])
    prof = profile(lambda z: _linear(z) - _linear(x), x, JAC, FREE, LO, HI, 0.02)
    assert _se() == pytest.approx(0.0528, abs=1e-4)
    assert prof["edges"][0] == "range" and prof["interval"][0] == 0.0
    assert prof["points"][0] == pytest.approx((0.0, (0.05 / _se()) ** 2), rel=1e-9)
    assert "0 (the end of its range)" in profile_text(dict(profile=dict(prof, parameter="f")))


def test_a_re_run_without_a_value_ends_its_side_at_the_last_probe():
    def fails_above(x):
        return np.full(4, np.nan) if x[0] > 0.31 else _linear(x)
    prof = profile(fails_above, TRUTH.copy(), JAC, FREE, LO, HI, 0.01)
    assert prof["edges"][1] == "probed" and prof["interval"][1] == 0.3
    assert all(math.isfinite(r) for _, r in prof["points"])
