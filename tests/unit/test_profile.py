"""The profile interval (pipeline.loop.profile) on residuals written down: a
linear model with a correlated knob, one whose re-runs fail, one bounded by
its range, knobs that act far from linearly, re-runs that scatter."""
import math

import numpy as np
import pytest

from pipeline.loop.profile import profile, rerun_scatter
from pipeline.loop.refine import fit_by_reruns
from pipeline.report.improve_text import probes_text, profile_text

JAC = 10 * np.array([[1.0, 1.0], [2.0, 1.0], [1.0, 0.0], [0.5, 2.0]])   # size, knob
TRUTH = np.array([0.3, 0.1])
LO, HI = np.array([0.0, -1.0]), np.array([1.0, 1.0])
FREE = np.ones(2, bool)


def _linear(x):
    return JAC @ (np.clip(x, LO, HI) - TRUTH)


def _se():
    cov = np.linalg.inv(JAC.T @ JAC)
    return math.sqrt(cov[0, 0])


def _knobs_by_reruns(fun, jac, lo, hi, free):
    """The refit improve gives the profile: the other free coordinates fitted
    by re-runs, ``jac``'s columns their Jacobian."""
    rest = free & (np.arange(len(free)) != 0)
    return lambda x: fit_by_reruns(fun, x, lambda r: jac[:, rest], rest, lo, hi)


def _never(x):
    raise AssertionError("no probe here needs its knobs fitted by re-runs")


def test_a_linear_model_with_a_correlated_knob_gives_the_standard_error():
    """The knob re-fitted at each probe: the misfit rises by (d / s.e.)^2, 4
    at 2 s.e., so each edge lies 1 s.e. from the fit."""
    se = _se()
    # the knobs' one linear step is exact here: every run confirms its projection
    prof = profile(_linear, TRUTH.copy(), JAC, FREE, LO, HI, se, _never)
    assert prof["edges"] == ("rise", "rise")
    assert prof["interval"] == pytest.approx((0.3 - se, 0.3 + se), rel=1e-9)
    rises = [r for v, r in prof["points"] if v != 0.3]
    assert rises == pytest.approx([4.0, 4.0], rel=1e-9)
    assert prof["refitted"] == []


def test_the_range_ends_a_side_where_the_misfit_stays_flat():
    """A fit at 0.05 (its s.e. 0.053) probed with steps of 2 x 0.02: the
    misfit rises by 0.57 at 0.01 and by 0.9 at 0, where the range ends."""
    x = np.array([0.05, 0.1])
    prof = profile(lambda z: _linear(z) - _linear(x), x, JAC, FREE, LO, HI, 0.02, _never)
    assert _se() == pytest.approx(0.0528, abs=1e-4)
    assert prof["edges"][0] == "range" and prof["interval"][0] == 0.0
    assert prof["points"][0] == pytest.approx((0.0, (0.05 / _se()) ** 2), rel=1e-9)
    assert "0 (the end of its range)" in profile_text(dict(profile=dict(prof, parameter="f")))


def test_a_re_run_without_a_value_ends_its_side_at_the_last_probe():
    def fails_above(x):
        return np.full(4, np.nan) if x[0] > 0.31 else _linear(x)
    prof = profile(fails_above, TRUTH.copy(), JAC, FREE, LO, HI, 0.01, _never)
    assert prof["edges"][1] == "probed" and prof["interval"][1] == 0.3
    assert all(math.isfinite(r) for _, r in prof["points"])


N, PACKINGS = 24, 3
KNOBS = np.random.default_rng(7).normal(size=(N, 2))
SIZE_COLUMN = np.random.default_rng(8).uniform(2.0, 6.0, N)


def _jittered(seed, jitter, saturates_at=None):
    """(fun, draws, exact, jac) of a model of N points run on PACKINGS paired
    packings: the size acts linearly along SIZE_COLUMN (up to
    ``saturates_at``, flat beyond), two knobs along KNOBS, and every distinct
    x re-draws each packing's value with standard deviation ``jitter``
    (sigma units), as a re-run's failure path moves; ``exact`` the residuals
    without the re-draws."""
    noise = np.random.default_rng(seed).normal(size=N)
    truth = 0.5

    def act(size):
        return size if saturates_at is None else min(size, saturates_at)

    def exact(x):
        return SIZE_COLUMN * (act(x[0]) - act(truth)) + KNOBS @ x[1:] - noise

    def draws(x):
        draw = np.random.default_rng([seed, *np.round(np.abs(x) * 1e6).astype(int)])
        return exact(x)[:, None] + jitter * draw.normal(size=(N, PACKINGS))

    jac = np.column_stack([SIZE_COLUMN, KNOBS])
    return (lambda x: draws(x).mean(axis=1)), draws, exact, jac


def _sides(seeds, jitter, saturates_at, with_draws):
    """Each seed's profile about its least-squares fit; on a plateau the size
    is held at 0.5 (any size beyond the knee fits as well) and the knobs
    fitted."""
    lo, hi, free = np.array([0.0, -5, -5]), np.array([1.0, 5, 5]), np.ones(3, bool)
    out = []
    for seed in seeds:
        fun, draws, exact, jac = _jittered(seed, jitter, saturates_at)
        x = np.array([0.5, 0.0, 0.0])
        fitted = slice(0 if saturates_at is None else 1, None)
        x[fitted] -= np.linalg.pinv(jac[:, fitted]) @ exact(x)
        se = math.sqrt(np.linalg.inv(jac.T @ jac)[0, 0])
        out.append(profile(fun, x, jac, free, lo, hi, se,
                           _knobs_by_reruns(fun, jac, lo, hi, free),
                           draws=draws if with_draws else None))
    return out


def test_re_run_scatter_on_a_plateau_is_not_taken_for_a_bound():
    """A size that stopped acting at 0.25, fitted at 0.5 on its plateau: the
    upper side's rise is the re-runs' scatter alone. Taken as exact, the
    re-runs bound it in about half the seeds; with their paired scatter
    counted, in few: each probe is a one-sided test at two standard
    deviations (2.3 %), three probes a side."""
    seeds = range(200)
    exact = _sides(seeds, 0.5, 0.25, with_draws=False)
    counted = _sides(seeds, 0.5, 0.25, with_draws=True)
    assert np.mean([p["edges"][1] == "rise" for p in exact]) > 0.3
    assert np.mean([p["edges"][1] == "rise" for p in counted]) < 3 * 0.023 + 0.01
    # on the plateau the rise is scatter alone: its mean is near zero (the fit's
    # run scatters as much as the probe's) and its spread what the scatter says.
    # On the plateau the knobs' linear step follows a signature the size no longer
    # has, so about one probe in four has its knobs fitted by re-runs; it keeps
    # the least of those runs, a new draw each, which lowers its rise: a lower
    # rise only widens the interval
    rises = [r for p in counted for v, r in p["points"] if v > 0.5]
    spreads = [s for p in counted for v, s in p["scatter"] if v > 0.5]
    assert -0.35 * np.mean(spreads) < np.mean(rises) < 0.2 * np.mean(spreads)
    assert np.std(rises) == pytest.approx(np.mean(spreads), rel=0.25)
    refitted = sum(v > 0.5 for p in counted for v in p["refitted"])
    assert 0.1 * len(rises) < refitted < 0.35 * len(rises)


def test_a_size_that_acts_is_still_bounded_through_the_scatter():
    """The same jitter on a size acting linearly: the interval's edges are
    still found from the rise (at 4 or 8 s.e. where the scatter hides the
    first probe's), lie about one standard error from the fit, and the
    interval holds the hidden size about as often as a 68 % interval should
    (binomial s.d. over 200 seeds: 0.033)."""
    profiles = _sides(range(200), 0.5, None, with_draws=True)
    assert np.mean([p["edges"] == ("rise", "rise") for p in profiles]) > 0.95
    jac = _jittered(0, 0.5)[3]
    se = math.sqrt(np.linalg.inv(jac.T @ jac)[0, 0])
    half = [0.5 * (p["interval"][1] - p["interval"][0]) / se for p in profiles]
    assert np.median(half) == pytest.approx(1.0, abs=0.15)
    held = np.mean([p["interval"][0] <= 0.5 <= p["interval"][1] for p in profiles])
    assert 0.68 - 0.1 < held < 0.68 + 0.1


def test_the_scatter_of_a_rise_written_down():
    """Residuals 1 at three points, each point's paired differences (1, -1, 0):
    tau^2 = 1/3 each, so the rise's variance is 4 x 3 / 3 + 2 x 3 / 9."""
    keep = np.eye(3)
    diff = np.tile([1.0, -1.0, 0.0], (3, 1))
    assert rerun_scatter(keep, np.ones(3), diff) == pytest.approx(math.sqrt(4 + 2 / 3))
    assert rerun_scatter(keep, np.ones(3), np.zeros((3, 3))) == 0.0
    # one finished packing: its point's scatter is unknown and adds nothing
    diff[0, 1:] = np.nan
    assert rerun_scatter(keep, np.ones(3), diff) == pytest.approx(math.sqrt(8 / 3 + 4 / 9))


def test_the_report_lists_each_re_run_with_its_scatter():
    prof = dict(parameter="friction", points=[(0.2, 14.67), (0.3, 0.0), (0.4, -0.5)],
                scatter=[(0.2, 7.822), (0.4, 0.0)])
    assert probes_text(prof) == ("friction 0.2: misfit +14.7 (re-runs scatter it by +- "
                                 "7.82); friction 0.4: misfit -0.5")


def test_a_knob_at_its_bound_ends_the_interval_once_re_runs_fit_it():
    """r = s (d + k) with the knob bounded to |k| <= 1: at the fit its
    signature cancels any size, so the projection never rises, while no knob
    in range cancels a size beyond |d| = 1, where the misfit is exactly
    |s|^2 (|d| - 1)^2, 1 at |d| = 1 + 1/|s| = 1.04. Fitted by re-runs at the
    probes (d = 1, 2 at a standard error of 0.5), the edges lie there."""
    s = 10 * np.array([1.0, 2.0, 1.0, 0.5])
    lo, hi = np.array([-5.0, -1.0]), np.array([5.0, 1.0])

    def fun(x):
        return s * (x[0] + np.clip(x[1], -1.0, 1.0))
    jac = np.column_stack([s, s])
    prof = profile(fun, np.zeros(2), jac, FREE, lo, hi, 0.5,
                   _knobs_by_reruns(fun, jac, lo, hi, FREE))
    assert prof["edges"] == ("rise", "rise")
    assert prof["interval"] == pytest.approx((-1.04, 1.04), rel=1e-6)
    # at d = 1 the clipped linear step is exact; at 2 the projection said 0
    assert prof["refitted"] == [-2.0, 2.0]
    assert "2: misfit +625, the knobs fitted by re-runs" in probes_text(
        dict(prof, parameter="f"))


def test_re_runs_that_refit_an_aliased_knob_confirm_its_flat_profile():
    """A size fully aliased with a knob acting as exp(knob) - 1: the
    projection cancels every rise, while the run at the knob's one linear
    step, knob = -d, keeps s (d + exp(-d) - 1), a rise |s|^2 (d + exp(-d) -
    1)^2 beyond 1 from the second probe on (0.29 and 0.22 at d = -+0.2, 5.3
    and 3.1 at -+0.4). Fitted by re-runs, the knob cancels each of those
    probes' residual (knob = ln(2 - size)): the profile is flat, as the
    projection said, to the last probes."""
    s = 10 * np.array([1.0, 2.0, 1.0, 0.5])

    def fun(x):
        return s * ((x[0] - 1.0) + math.expm1(x[1]))
    jac = np.column_stack([s, s])
    lo, hi = np.array([0.0, -5.0]), np.array([2.0, 5.0])

    def refit(x):
        # the knob's column at each run, s e^k with e^k read off the run, as
        # improve takes the knobs' columns at each run (refine.Knobs.at)
        return fit_by_reruns(fun, x, lambda r: (s * (r[0] / s[0] + 2.0 - x[0]))[:, None],
                             np.array([False, True]), lo, hi)
    prof = profile(fun, np.array([1.0, 0.0]), jac, FREE, lo, hi, 0.1, refit)
    assert prof["edges"] == ("probed", "probed")
    assert prof["interval"] == pytest.approx((0.2, 1.8))
    assert prof["refitted"] == pytest.approx([0.2, 0.6, 1.4, 1.8])
    assert all(abs(rise) < 1e-3 for _, rise in prof["points"])
