"""The cell list finds exactly the brute-force pair set."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from dem_core.kernels.neighbors import find_pairs, linear_candidates, row_starts


def brute_force(pos, rad, reach):
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    gap = d - rad[:, None] - rad[None, :]
    i, j = np.nonzero(np.triu(gap < reach, k=1))
    return set(zip(i.tolist(), j.tolist()))


@settings(max_examples=60, deadline=None)
@given(n=st.integers(2, 300), seed=st.integers(0, 2 ** 31), spread=st.floats(0.01, 0.2),
       reach=st.floats(0.0, 2e-3), polydisperse=st.booleans())
def test_cell_list_matches_brute_force(n, seed, spread, reach, polydisperse):
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, spread, (n, 2))
    rad = rng.uniform(0.2e-3, 2e-3, n) if polydisperse else np.full(n, 1e-3)
    pi, pj = find_pairs(pos, rad, reach)
    got = list(zip(pi.tolist(), pj.tolist()))
    assert len(got) == len(set(got))
    assert set(got) == brute_force(pos, rad, reach)
    assert got == sorted(got)                    # sorted by (i, j)


def test_runaway_disc_does_not_blow_up_the_grid():
    rng = np.random.default_rng(0)
    pos = rng.uniform(0, 0.05, (500, 2))
    pos[0] = [1e3, -1e3]                         # a fragment flung far away
    rad = np.full(500, 1e-3)
    pi, pj = find_pairs(pos, rad, 1e-4)
    assert set(zip(pi.tolist(), pj.tolist())) == brute_force(pos, rad, 1e-4)


def test_linear_candidates_skip_active_flat_joints_and_keep_shear_history():
    pos = np.array([[0.0, 0.0], [1.9e-3, 0.0], [0.0, 1.9e-3]])
    rad = np.full(3, 1e-3)
    label = np.array([0, 1, 1], np.int8)
    fj_i, fj_j = np.array([0], np.int32), np.array([1], np.int32)
    start = row_starts(fj_i, 3)
    # E* by mineral label, the interface's own compliance by family [m/Pa], friction
    fam = (np.array([10e9, 20e9]), np.array([2.0, 4.0]), np.array([0.0, 0.0, 1e-13]),
           np.array([0.0, 0.0, 3e-13]), np.array([0.1, 0.2, 0.3]))
    old_i, old_j, old_fs = np.array([0], np.int32), np.array([2], np.int32), np.array([5.0])
    for active, expect in ((1, {(0, 2)}), (0, {(0, 1), (0, 2)})):
        li, lj, kn, ks, mu, fs = linear_candidates(
            pos, rad, label, 1e-4, start, fj_j, np.array([active], np.uint8),
            old_i, old_j, old_fs, *fam)
        assert set(zip(li.tolist(), lj.tolist())) == expect
        k = list(zip(li.tolist(), lj.tolist())).index((0, 2))
        assert fs[k] == 5.0 and mu[k] == 0.3                     # mica-quartz family
        # half a mica disc, half a quartz disc and the interface in series, over 2 R
        assert kn[k] == pytest.approx(2e-3 / (1e-3 / 10e9 + 1e-3 / 20e9 + 1e-13), rel=1e-12)
        assert ks[k] == pytest.approx(2e-3 / (2e-3 / 10e9 + 4e-3 / 20e9 + 3e-13), rel=1e-12)
