"""Linear-contact and wall stiffness, the stable timestep, and the servo wall."""
import numpy as np
import pytest

from dem_core import genesis
from dem_core.lab.loading import bounds
from dem_core.simulation import Simulation
from dem_core.specimen import Layering, build_specimen
from helpers import GPa, MPa, UNBREAKABLE, bonded_cluster, hexagonal_cluster, material


def test_two_disc_linear_contact_stiffness():
    """k_n = E* 2 min(R) / (R1 + R2) (unit thickness), compression only."""
    r1, r2, emod, delta = 0.4e-3, 0.6e-3, 20 * GPa, 1e-8
    sim = Simulation(np.array([[0.0, 0.0], [r1 + r2 - delta, 0.0]]), np.array([r1, r2]),
                     np.zeros(2, np.int8), material(emod=emod))
    f, _ = sim.contact_forces(1e-7)
    assert f[1, 0] == pytest.approx(emod * 2 * r1 / (r1 + r2) * delta, rel=1e-9)
    sim.pos[1, 0] += 2 * delta                    # separated: nothing
    f, _ = sim.contact_forces(1e-7)
    assert np.all(f == 0.0)


def test_wall_contact_stiffness_is_2_emod():
    r, emod, delta = 0.5e-3, 20 * GPa, 1e-8
    sim = Simulation(np.array([[0.0, r - delta]]), np.array([r]), np.zeros(1, np.int8),
                     material(emod=emod))
    sim.add_wall("floor", (0.0, 0.0), (0.0, 1.0))
    f, _ = sim.contact_forces(1e-7)
    assert f[0, 1] == pytest.approx(2 * emod * delta, rel=1e-9)
    assert sim.wall_force("floor")[1] == pytest.approx(-2 * emod * delta, rel=1e-9)


@pytest.mark.parametrize("theta_deg", [0.0, 20.0, -35.0])
def test_curved_jaw_pushes_a_disc_towards_its_centre(theta_deg):
    """A concave jaw of radius R_j: a disc of radius r at distance R_j - r + delta
    from the jaw's centre feels 2 E* delta along the radius, inwards, wherever
    it sits on the arc; the jaw feels the opposite."""
    r, emod, delta, rj, apex = 0.5e-3, 20 * GPa, 1e-8, 0.04, 0.05
    centre = np.array([0.0, apex - rj])
    e = np.array([np.sin(np.radians(theta_deg)), np.cos(np.radians(theta_deg))])
    sim = Simulation(np.array([centre + (rj - r + delta) * e]), np.array([r]),
                     np.zeros(1, np.int8), material(emod=emod))
    sim.add_wall("jaw", (0.0, apex), (0.0, -1.0), radius=rj)
    f, _ = sim.contact_forces(1e-7)
    np.testing.assert_allclose(f[0], -2 * emod * delta * e, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(sim.wall_force("jaw"), 2 * emod * delta * e, rtol=1e-6,
                               atol=1e-12)
    sim.pos[0] = centre + (rj - r - delta) * e          # inside the arc: nothing
    f, _ = sim.contact_forces(1e-7)
    assert np.all(f == 0.0)


def test_curved_jaw_ignores_discs_beyond_its_centre():
    """The jaw is the half circle on its apex side: a disc across the full
    circle from the apex is not touched."""
    r, rj, apex = 0.5e-3, 0.04, 0.05
    sim = Simulation(np.array([[0.0, apex - 2 * rj + r - 1e-6]]), np.array([r]),
                     np.zeros(1, np.int8), material(emod=20 * GPa))
    sim.add_wall("jaw", (0.0, apex), (0.0, -1.0), radius=rj)
    f, _ = sim.contact_forces(1e-7)
    assert np.all(f == 0.0)


def test_a_negative_jaw_radius_is_refused():
    sim = Simulation(np.zeros((1, 2)), np.array([1e-3]), np.zeros(1, np.int8), material())
    with pytest.raises(ValueError, match="radius = -0.01 m is outside the allowed range"):
        sim.add_wall("jaw", (0.0, 0.0), (0.0, 1.0), radius=-0.01)


def test_isrm_jaws_start_touching_the_disc_without_overlap():
    """The jaws are wider than the disc's curvature, so each must stop at the
    first rim disc it meets, which need not be the highest: no overlap, and a
    zero gap at one disc per jaw."""
    from dem_core.lab.loading import add_platens
    pk = genesis.disc(0.054, 0.8e-3, 1.2e-3, seed=3)
    sim = Simulation(pk.pos, pk.rad, np.zeros(len(pk.rad), np.int8), material())
    lo, hi = bounds(sim)
    rj = 1.5 * 0.027
    axis = 0.5 * (lo[0] + hi[0])
    add_platens(sim, jaw_radius=rj, axis_x=axis)
    for name, sign in (("bottom", 1.0), ("top", -1.0)):
        centre = sim.wall_position(name) + np.array([0.0, sign * rj])
        on_side = sign * (centre[1] - sim.pos[:, 1]) > 0
        gap = rj - np.hypot(*(centre - sim.pos[on_side]).T) - sim.rad[on_side]
        assert gap.min() == pytest.approx(0.0, abs=1e-12)
    sim.contact_forces(1e-7)
    # touching to round-off: a few 1e-18 m of overlap, under a micronewton per metre
    for name in ("bottom", "top"):
        assert np.abs(sim.wall_force(name)).max() < 1e-6


def _stiffness_matrix(sim, h=1e-10, dt=1e-7):
    """K = -dF/dq by central differences (x, y, R theta per disc). Each DOF is
    displaced together with the matching velocity h / dt, so the incremental
    shear springs contribute too."""
    n = len(sim.rad)
    k = np.zeros((3 * n, 3 * n))
    for a in range(3 * n):
        cols = []
        for sgn in (1, -1):
            s = bonded_cluster(sim.pos, sim.rad, sim.material)
            if a % 3 < 2:
                s.pos[a // 3, a % 3] += sgn * h
                s.vel[a // 3, a % 3] = sgn * h / dt
            else:
                s.rot[a // 3] += sgn * h / sim.rad[a // 3]
                s.spin[a // 3] = sgn * h / sim.rad[a // 3] / dt
            f, m = s.contact_forces(dt)
            cols.append(np.column_stack([f, m]).ravel())
        k[:, a] = -(cols[0] - cols[1]) / (2 * h)
        if a % 3 == 2:
            k[:, a] *= sim.rad[a // 3]
    return k


@pytest.mark.parametrize("kratio", [1.0, 2.0, 3.0])
def test_timestep_below_the_leapfrog_limit_of_a_bonded_cluster(kratio):
    pos, rad = hexagonal_cluster(rings=2)
    sim = bonded_cluster(pos, rad * np.linspace(1.0, 1.3, len(rad)), material(
        kratio=kratio, **UNBREAKABLE))
    k = _stiffness_matrix(sim)
    m = np.column_stack([sim.mass, sim.mass, sim.inertia]).ravel()
    omega_max = np.sqrt(np.max(np.linalg.eigvals(k / m[:, None]).real))
    dt_limit = 2.0 / omega_max                    # leapfrog is stable below 2 / omega_max
    dt = sim.critical_timestep()
    assert dt < 0.8 * dt_limit
    assert dt > 0.3 * dt_limit                    # and not needlessly small


def test_servo_walls_hold_the_target_stress():
    pk = genesis.rectangle(0.02, 0.02, 0.8e-3, 1.2e-3, seed=4)
    sim = build_specimen(pk, material(bonded_fraction=1.0, **UNBREAKABLE), Layering())
    lo, hi = bounds(sim)
    for name, p, n in (("bottom", lo, (0, 1)), ("top", hi, (0, -1)), ("left", lo, (1, 0)),
                       ("right", hi, (-1, 0))):
        sim.add_wall(name, p, n)
    target = 2 * MPa
    for name, other in (("left", ("bottom", "top")), ("right", ("bottom", "top")),
                        ("bottom", ("left", "right")), ("top", ("left", "right"))):
        sim.set_wall_servo(name, target, between=other, vmax=0.05)
    sim.run(20000)
    height = sim.wall_position("top")[1] - sim.wall_position("bottom")[1]
    width = sim.wall_position("right")[0] - sim.wall_position("left")[0]
    assert sim.wall_force("left")[0] / height == pytest.approx(-target, rel=0.02)
    assert sim.wall_force("top")[1] / width == pytest.approx(target, rel=0.02)


def test_a_wall_from_afar_meets_a_disc_at_rest():
    """Walls check only the discs near them and refresh that list as they move:
    a platen starting 80 skins below a resting disc must still push it, exactly
    as when every disc is a candidate (a skin as large as the whole model)."""
    r, v, dt = 0.5e-3, 10.0, 2e-8         # dt: a tenth of sqrt(m / k_n)
    outcomes = []
    for skin in (None, 1.0):
        sim = Simulation(np.array([[0.0, 0.0105]]), np.array([r]), np.zeros(1, np.int8),
                         material(emod=20 * GPa), skin=skin)
        sim.add_wall("floor", (0.0, 0.0), (0.0, 1.0))
        sim.set_wall_velocity("floor", (0.0, v))
        sim.dt = dt
        sim.run(int(0.0105 / (v * dt)))                   # one call: the kernel refreshes
        outcomes.append((sim.pos.copy(), sim.vel.copy()))
    assert outcomes[0][1][0, 1] > 0.5 * v                 # pushed up by the platen
    np.testing.assert_array_equal(outcomes[0][0], outcomes[1][0])
    np.testing.assert_array_equal(outcomes[0][1], outcomes[1][1])
