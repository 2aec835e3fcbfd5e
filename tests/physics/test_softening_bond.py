"""A flat joint with a fracture energy against the closed forms of linear
softening: stress kn g up to sigma_b, then sigma_b (w_f - g) / (w_f - g_p) to zero
at w_f = 2 G_f / sigma_b, unloading along the secant, and G_f dissipated per unit
area whatever the particle size."""
import numpy as np
import pytest

from dem_core.energy import bonded_strain_energy
from helpers import GPa, MPa, disc_pair

EMOD = 30 * GPa
SIGB = 10 * MPa


def _kn(r):
    return EMOD / (2 * r)                 # per unit area, L = R1 + R2


def _pull(sim, openings, dt=1e-7):
    """Normal stress on the interface [Pa, tension positive] at each opening of
    disc 1 away from disc 0 (set, not stepped: no velocity, no shear)."""
    x0 = sim.rad[0] + sim.rad[1]             # touching, disc 0 at the origin
    area = 2 * sim.fj.rbar[0]
    out = []
    for g in openings:
        sim.pos[1, 0] = x0 + g
        f, _ = sim.contact_forces(dt)
        out.append(-f[1, 0] / area)
    return np.array(out)


def _softening_pair(r=0.5e-3, gf=10.0, **kw):
    kw = dict(dict(tensile_strength=SIGB, cohesion=1e12, emod=EMOD), **kw)
    return disc_pair(r, r, fracture_energy=gf, **kw)


def _expected(g, r, gf):
    gp, wf = SIGB / _kn(r), 2 * gf / SIGB
    return np.where(g <= gp, _kn(r) * g, np.clip(SIGB * (wf - g) / (wf - gp), 0.0, None))


def test_monotonic_opening_follows_the_linear_softening_law():
    r, gf = 0.5e-3, 10.0
    wf = 2 * gf / SIGB
    g = np.linspace(0.0, 1.2 * wf, 1201)
    sim = _softening_pair(r, gf)
    sig = _pull(sim, g)
    assert np.allclose(sig, _expected(g, r, gf), rtol=1e-9, atol=1e-6 * SIGB)
    assert sig.max() == pytest.approx(SIGB, rel=1e-2)
    # it breaks (and is logged as a tensile crack) only where it carries nothing
    assert sim.n_cracks == 4 and set(sim.cracks()["mode"]) == {1}
    first = np.argmax(g >= wf)
    assert np.all(sig[first:] == 0.0)


@pytest.mark.parametrize("r", [1e-3, 0.5e-3, 0.25e-3])
def test_work_to_failure_per_unit_area_is_the_fracture_energy(r):
    gf = 10.0
    g = np.linspace(0.0, 1.05 * 2 * gf / SIGB, 20001)
    sig = _pull(_softening_pair(r, gf), g)
    assert np.trapezoid(sig, g) == pytest.approx(gf, rel=2e-3)


def test_a_brittle_bond_dissipates_more_the_larger_its_discs():
    """With G_f = 0 the work to failure is the elastic energy at the strength,
    sigma_b^2 / (2 kn) = sigma_b^2 R / E*: it doubles with the radius."""
    works = []
    for r in (1e-3, 0.5e-3):
        gp = SIGB / _kn(r)
        g = np.linspace(0.0, 1.5 * gp, 15001)
        sig = _pull(_softening_pair(r, 0.0), g)
        works.append(np.trapezoid(sig, g))
        assert works[-1] == pytest.approx(SIGB ** 2 / (2 * _kn(r)), rel=2e-3)
    assert works[0] / works[1] == pytest.approx(2.0, rel=4e-3)


def test_a_fracture_energy_below_the_elastic_one_is_the_brittle_bond_bit_for_bit():
    r = 0.5e-3
    elastic = SIGB ** 2 / (2 * _kn(r))
    g = np.linspace(0.0, 2 * SIGB / _kn(r), 301)
    brittle, weak = _softening_pair(r, 0.0), _softening_pair(r, 0.9 * elastic)
    assert np.array_equal(_pull(brittle, g), _pull(weak, g))
    assert np.array_equal(brittle.cracks()["mode"], weak.cracks()["mode"])


def test_unloading_follows_the_secant_and_closing_is_fully_stiff():
    r, gf = 0.5e-3, 10.0
    kn = _kn(r)
    gp, wf = SIGB / kn, 2 * gf / SIGB
    g1 = gp + 0.5 * (wf - gp)                 # half the strength left
    sim = _softening_pair(r, gf)
    up = _pull(sim, np.linspace(0.0, g1, 501))
    assert up[-1] == pytest.approx(0.5 * SIGB, rel=1e-9)
    back = _pull(sim, [0.5 * g1, 0.0, -0.1 * gp, 0.5 * g1, g1])
    assert back[0] == pytest.approx(0.25 * SIGB, rel=1e-9)     # secant to the origin
    assert back[1] == pytest.approx(0.0, abs=1e-6 * SIGB)
    assert back[2] == pytest.approx(-0.1 * SIGB, rel=1e-9)     # kn in compression
    assert back[3:] == pytest.approx([0.25 * SIGB, 0.5 * SIGB], rel=1e-9)  # no new damage
    assert sim.n_cracks == 0
    further = _pull(sim, [g1 + 0.1 * (wf - gp)])
    assert further[0] == pytest.approx(0.4 * SIGB, rel=1e-9)   # back on the softening line


def test_a_softening_bond_stores_what_its_secant_gives_back():
    """At half the strength left, the energy recoverable by unloading along the
    secant is 1/2 (sigma_b / 2) g per unit area; the rest is dissipated."""
    r, gf = 0.5e-3, 10.0
    gp, wf = SIGB / _kn(r), 2 * gf / SIGB
    g1 = gp + 0.5 * (wf - gp)
    sim = _softening_pair(r, gf)
    _pull(sim, np.linspace(0.0, g1, 501))
    stored = bonded_strain_energy(sim.pos, sim.rot, sim.rad, sim.fj)
    assert stored == pytest.approx(0.5 * (0.5 * SIGB) * g1 * 2 * sim.fj.rbar[0], rel=1e-9)


def test_cohesion_falls_with_the_tensile_capacity_left():
    """Half the tensile strength left: the element fails in shear at half its
    cohesion (friction angle 0, so the normal stress does not enter)."""
    r, gf, cb = 0.5e-3, 10.0, 30 * MPa
    kn = _kn(r)
    ks = kn / 2.0                               # kratio 2
    gp, wf = SIGB / kn, 2 * gf / SIGB
    g1 = gp + 0.5 * (wf - gp)
    dt = 1e-7
    for factor, breaks in ((0.99, False), (1.01, True)):
        sim = _softening_pair(r, gf, cohesion=cb, friction_angle_deg=0.0)
        _pull(sim, np.linspace(0.0, g1, 501), dt)
        sim.vel[1, 1] = factor * 0.5 * cb / ks / dt
        sim.contact_forces(dt)
        assert (sim.n_cracks == 4) is breaks
        if breaks:
            assert set(sim.cracks()["mode"]) == {2}
