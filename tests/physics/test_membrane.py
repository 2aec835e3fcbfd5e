"""The pressure-loaded membrane: a uniform pressure on each side, exactly;
an elastic specimen does not care which boundary confines it."""
import numpy as np
import pytest

from dem_core import genesis
from dem_core.lab import Loading, biaxial
from dem_core.lab.loading import add_platens
from dem_core.specimen import Layering, build_specimen
from helpers import MPa, UNBREAKABLE, material
from pipeline.run.properties import tangent_modulus

TINY = (1.6e-3, 2.4e-3)


@pytest.fixture(scope="module")
def rectangle():
    return genesis.rectangle(0.054, 0.108, *TINY, seed=1)


def test_a_rigid_block_feels_the_pressure_times_its_height_on_each_side(rectangle):
    """An unbonded packing held still between platens: each strip's pressure
    p x h lands on the disc reaching farthest out on each side, so each side
    carries p x H in all and the block's resultant is zero."""
    sim = build_specimen(rectangle, material(**UNBREAKABLE), Layering(0.0))
    height = add_platens(sim)
    sim.dt = sim.critical_timestep()
    f0, _ = sim.contact_forces()
    p, strips = 3 * MPa, 37
    sim.set_membrane(p, strips)
    f, m = sim.contact_forces()
    extra = f - f0
    bottom = sim.wall_position("bottom")[1]
    k = np.minimum(((sim.pos[:, 1] - bottom) / (height / strips)).astype(int), strips - 1)
    expected = np.zeros(len(sim.rad))
    for s in range(strips):
        inside = np.flatnonzero(k == s)
        expected[inside[np.argmin((sim.pos[:, 0] - sim.rad)[inside])]] += p * height / strips
        expected[inside[np.argmax((sim.pos[:, 0] + sim.rad)[inside])]] -= p * height / strips
    assert extra[:, 0] == pytest.approx(expected, abs=1e-9 * p * height)
    assert np.all(extra[:, 1] == 0.0)
    assert extra[extra[:, 0] > 0, 0].sum() == pytest.approx(p * height, rel=1e-12)
    assert extra[:, 0].sum() == pytest.approx(0.0, abs=1e-9 * p * height)
    assert sim.membrane_force() == pytest.approx(p * height, rel=1e-12)
    width = np.mean([(sim.pos[:, 0] + sim.rad)[k == s].max()
                     - (sim.pos[:, 0] - sim.rad)[k == s].min() for s in range(strips)])
    assert sim.membrane_width() == pytest.approx(width, rel=1e-12)


def test_bad_membrane_settings_are_refused(rectangle):
    sim = build_specimen(rectangle, material(**UNBREAKABLE), Layering(0.0))
    add_platens(sim)
    with pytest.raises(ValueError, match=r"membrane pressure = -1.0 Pa is outside the allowed"
                                         r" range \[0, inf\)"):
        sim.set_membrane(-1.0)
    with pytest.raises(ValueError, match="membrane strips = 0 must be a whole number >= 1"):
        sim.set_membrane(1e6, 0)
    with pytest.raises(ValueError, match="boundary = 'rubber' is not one of walls, membrane"):
        biaxial(sim, 0.0, 2 * MPa, boundary="rubber")


def test_an_elastic_specimen_gives_the_same_modulus_with_either_boundary(rectangle):
    """Below any cracking the confinement is a uniform stress either way, so
    the tangent modulus and the held sigma_3 agree; the membrane holds sigma_3
    to the pressure itself."""
    mat = material(installation_gap_ratio=0.1, **UNBREAKABLE)
    out = {}
    for boundary in ("walls", "membrane"):
        r = biaxial(build_specimen(rectangle, mat, Layering(30.0)), 30.0, 4 * MPa,
                    Loading(platen_speed=0.02, strain_limit=6e-4, elastic_speedup=1.0),
                    boundary=boundary)
        assert len(r.cracks["mode"]) == 0
        assert r.info["confinement_held"], r.info
        assert r.info["lateral_boundary"] == boundary
        out[boundary] = tangent_modulus(r.history, 4 * MPa)
    assert out["membrane"] == pytest.approx(out["walls"], rel=0.02), out


def test_rigid_walls_do_not_make_a_specimen_weaker_than_the_membrane(rectangle):
    """Rigid walls force both sides to stay straight, a kinematic constraint
    the membrane does not impose: its sides follow the bulge, so its peak is
    not above the walls' (measured 9 % below on this packing), and the same
    specimen fails at a similar strength."""
    mat = material(installation_gap_ratio=0.1)
    peaks = {}
    for boundary in ("walls", "membrane"):
        r = biaxial(build_specimen(rectangle, mat, Layering(0.0)), 0.0, 2 * MPa,
                    Loading(platen_speed=0.02), boundary=boundary)
        assert r.stop_reason == "post_peak"
        # the walls' servo lets sigma_3 stray by a few percent as cracks open
        # (docs/modelling.md, Boundaries); the membrane is the pressure itself
        held = dict(walls=0.05, membrane=1e-6)[boundary]
        assert r.info["confinement_error_to_peak"] < held, boundary
        peaks[boundary] = r.peak_stress
    assert 0.8 * peaks["walls"] < peaks["membrane"] <= 1.01 * peaks["walls"], peaks


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_platens_confine_over_the_width_the_axial_stress_is_measured_over(seed):
    """On a rough packing the membrane's mean width is about 1 % less than the
    bounding width; the platens' servo holds sigma_3 over the former, so the
    isotropic stage ends as soon as the pressure has ramped up, with the axial
    stress at sigma_3."""
    pk = genesis.rectangle(0.054, 0.108, *TINY, seed=seed)
    sim = build_specimen(pk, material(installation_gap_ratio=0.1, **UNBREAKABLE),
                         Layering(90.0))
    bounding = (pk.pos[:, 0] + pk.rad).max() - (pk.pos[:, 0] - pk.rad).min()
    load = Loading(platen_speed=0.02, strain_limit=2e-5, elastic_speedup=1.0)
    r = biaxial(sim, 90.0, 4 * MPa, load, boundary="membrane")
    assert r.info["confinement_steps"] <= load.ramp_steps + 10 * load.record_every
    assert r.geometry["confined_width"] < 0.998 * bounding
    assert r.history["axial_stress"][0] == pytest.approx(4 * MPa, rel=0.02)
