"""Genesis: density, stress, shape, and bit-for-bit determinism."""
import math

import numpy as np
import pytest

from dem_core import genesis
from dem_core.lab.loading import add_platens
from dem_core.specimen import Layering, build_specimen
from helpers import material

RMIN, RMAX = 1.6e-3, 2.4e-3     # coarse discs keep the tests fast


@pytest.fixture(scope="module")
def packing():
    return genesis.rectangle(0.054, 0.108, RMIN, RMAX, seed=11)


def test_rectangle_is_dense_and_at_the_packing_stress(packing):
    mean_area = math.pi * (RMIN ** 2 + RMIN * RMAX + RMAX ** 2) / 3
    assert packing.n == round((1 - genesis.PACKING_POROSITY) * 0.054 * 0.108 / mean_area)
    assert 0.14 < packing.porosity < 0.21        # dense random discs with wall effects
    assert packing.stress == pytest.approx(genesis.PACKING_STRESS, rel=0.1)
    lo = (packing.pos - packing.rad[:, None]).min(axis=0)
    hi = (packing.pos + packing.rad[:, None]).max(axis=0)
    assert np.all(lo > -1e-4) and hi[0] < 0.054 + 1e-4 and hi[1] < 0.108 + 1e-4
    # the radius servo scales radii uniformly: the spread keeps its ratio
    assert packing.rad.max() / packing.rad.min() == pytest.approx(RMAX / RMIN, rel=0.01)


def test_disc_is_round():
    pk = genesis.disc(0.054, RMIN, RMAX, seed=2)
    r = np.hypot(*(pk.pos - pk.center).T) + pk.rad
    assert r.max() <= 0.027 + 1e-12
    assert pk.width == pytest.approx(0.054, rel=0.05)
    # discs fill the circle evenly: the outer ring holds its area share of discs
    outer = np.mean(np.hypot(*(pk.pos - pk.center).T) > 0.5 * 0.027)
    assert outer == pytest.approx(0.75, abs=0.08)


def test_same_seed_same_specimen_bit_for_bit(packing):
    again = genesis.rectangle(0.054, 0.108, RMIN, RMAX, seed=11)
    assert np.array_equal(again.pos, packing.pos) and np.array_equal(again.rad, packing.rad)
    other = genesis.rectangle(0.054, 0.108, RMIN, RMAX, seed=12)
    assert not np.array_equal(other.pos[:10], packing.pos[:10])


def test_same_seed_same_loading_history(packing):
    mat = material(installation_gap_ratio=0.1, bonded_fraction=0.86)
    runs = []
    for _ in range(2):
        sim = build_specimen(packing, mat, Layering(30.0))
        add_platens(sim)
        sim.set_wall_velocity("top", (0.0, -0.5))
        sim.run(3000)
        runs.append((sim.pos.copy(), sim.rot.copy(), sim.fj.state.copy(), sim.cracks()))
    assert np.array_equal(runs[0][0], runs[1][0]) and np.array_equal(runs[0][1], runs[1][1])
    assert np.array_equal(runs[0][2], runs[1][2])
    assert all(np.array_equal(runs[0][3][k], runs[1][3][k]) for k in runs[0][3])


def test_bonded_fraction_per_contact(packing):
    mat = material(installation_gap_ratio=0.1, bonded_fraction=0.86)
    sim = build_specimen(packing, mat, Layering(0.0))
    bonded = sim.fj.state == 3
    assert np.all(bonded.all(axis=1) | ~bonded.any(axis=1))    # whole contacts
    assert bonded[:, 0].mean() == pytest.approx(0.86, abs=3 / np.sqrt(len(sim.fj)))
    per_element = build_specimen(packing, mat.replace(bonded_fraction_mode="element"),
                                 Layering(0.0))
    assert (per_element.fj.state == 3).mean() == pytest.approx(0.86, abs=0.03)
    # the bonded set does not depend on the layering angle
    other = build_specimen(packing, mat, Layering(60.0))
    assert np.array_equal(other.fj.state, sim.fj.state)
