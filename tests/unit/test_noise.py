"""The uncertainty of a residual, counted once (pipeline.loop.noise), and the
diagnosis' false-alarm rate it gives: with no effect missing, the lack-of-fit
p-value is uniform over [0, 1], so a test at level alpha alarms in a fraction
alpha of the cases."""
import math

import numpy as np
import pytest
from scipy import stats

from pipeline.loop.noise import pooled, residual_sigma
from pipeline.loop.ranking import ALPHA, rank

UCS, E = ("ucs", "peak_stress"), ("ucs", "youngs_modulus")


def test_each_mean_counts_its_own_sampling_once():
    """Model: packing scatter over sqrt(N); measured: replicate scatter over
    sqrt(n), or the file's std for a single specimen."""
    keys = [UCS, UCS, E]
    s = residual_sigma(keys, model_mean=[100.0, 100.0, 40.0], model_std=[10.0, 10.0, 2.0],
                       packings=[4, 4, 4], measured=[90.0, 110.0, 41.0],
                       measured_std=[math.nan, math.nan, 1.5], specimens=[3, 3, 1],
                       scatter=[9.0, 11.0, math.nan], default_rel_std=0.05)
    assert s.model == pytest.approx([5.0, 5.0, 1.0], rel=1e-12)
    # pooled relative variance of the two replicated points: (0.1^2 + 0.1^2) / 2
    assert s.measured[:2] == pytest.approx([9.0 / math.sqrt(3), 11.0 / math.sqrt(3)],
                                           rel=1e-12)
    assert s.measured[2] == 1.5
    assert s.sigma == pytest.approx(np.hypot(s.model, s.measured), rel=1e-12)


def test_pooling_weights_each_point_by_its_degrees_of_freedom():
    var, dof = pooled([UCS, UCS], [10.0, 10.0], [1.0, 2.0], [2, 4])
    assert dof[UCS] == 4
    assert var[UCS] == pytest.approx((1 * 0.01 + 3 * 0.04) / 4, rel=1e-12)


def test_known_stds_leave_the_chi_square_and_estimated_ones_count_their_dof():
    known = residual_sigma([UCS] * 4, [100.0] * 4, [math.nan] * 4, [1] * 4, [95.0] * 4,
                           [5.0] * 4, [1] * 4, [math.nan] * 4, 0.05)
    assert math.isinf(known.dof)
    # all the variance from one pooled estimate on 4 x (3 - 1) dof: Satterthwaite
    # gives those 8 back
    est = residual_sigma([UCS] * 4, [100.0] * 4, [5.0] * 4, [3] * 4, [95.0] * 4,
                         [0.0] * 4, [1] * 4, [math.nan] * 4, 0.0)
    assert est.dof == pytest.approx(8.0, rel=1e-12)


def _null_p(rng, knobs, n_points=16, packings=3, specimens=3, rel_scatter=0.06,
            rel_noise=0.03):
    """One lab-like measurement set with nothing missing: the rock is the
    model's ensemble; the model and the rock each sample their own specimens."""
    keys = [UCS, E, ("triaxial", "peak_stress"), ("brazilian", "tensile_strength")] * (
        n_points // 4)
    truth = np.repeat([[80.0, 35.0, 120.0, 8.0]], n_points // 4, axis=0).ravel()
    truth = truth * rng.uniform(0.8, 1.2, n_points)
    model = truth[:, None] * (1 + rel_scatter * rng.standard_normal((n_points, packings)))
    rock = truth[:, None] * (1 + np.hypot(rel_scatter, rel_noise)
                             * rng.standard_normal((n_points, specimens)))
    s = residual_sigma(keys, model.mean(1), model.std(1, ddof=1), [packings] * n_points,
                       rock.mean(1), [rel_noise] * n_points, [specimens] * n_points,
                       rock.std(1, ddof=1), 0.05)
    verdict, _ = rank(model.mean(1) - rock.mean(1), s.sigma, knobs * truth[:, None], {},
                      noise=s)
    return verdict["p_lack_of_fit"]


def test_with_nothing_missing_the_lack_of_fit_p_is_uniform_and_alarms_at_its_level():
    rng = np.random.default_rng(7)
    knobs = rng.standard_normal((16, 5)) * 0.3
    p = np.array([_null_p(rng, knobs) for _ in range(400)])
    assert stats.kstest(p, "uniform").pvalue > 0.01
    # 4 false alarms expected at alpha = 0.01; the binomial's 99.9 % bound is 12
    assert (p < ALPHA).sum() <= 12


def test_the_simulated_p_is_the_same_in_every_process():
    """The null draws go to the pooled estimates in a fixed order, not in the
    order a set of keys happens to hash in (which changes between runs)."""
    import os
    import subprocess
    import sys
    code = ("import numpy as np\n"
            "from pipeline.loop.noise import residual_sigma\n"
            "from pipeline.loop.ranking import lack_of_fit\n"
            "keys = [('ucs', 'peak_stress'), ('brazilian', 'tensile_strength'),"
            " ('triaxial', 'peak_stress')] * 3\n"
            "s = residual_sigma(keys, np.arange(9.0) + 50, np.full(9, 3.0), [3] * 9,"
            " np.arange(9.0) + 51, [np.nan] * 9, [3] * 9, np.linspace(1, 4, 9), 0.05)\n"
            "y = np.linspace(-2, 2, 9)\n"
            "print(repr(lack_of_fit(y, 0, s, np.zeros((9, 0)))[2]))\n")
    out = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, env=dict(os.environ, PYTHONHASHSEED=str(seed))).stdout
           for seed in (1, 2, 3)}
    assert len(out) == 1
