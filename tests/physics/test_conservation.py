"""No walls, no damping: momentum to round-off, energy drift below 1e-3."""
import numpy as np

from dem_core.energy import bonded_strain_energy, kinetic_energy
from helpers import UNBREAKABLE, bonded_cluster, hexagonal_cluster, material


def _cluster(seed=3):
    pos, rad = hexagonal_cluster(rings=3)
    rng = np.random.default_rng(seed)
    rad = rad * rng.uniform(1.0, 1.02, len(rad))        # overlapping, installed flush
    sim = bonded_cluster(pos, rad, material(damping=0.0, **UNBREAKABLE))
    sim.vel[:] = rng.normal(0, 0.01, sim.vel.shape)
    sim.spin[:] = rng.normal(0, 20.0, sim.spin.shape)
    return sim


def _momenta(sim):
    p = (sim.mass[:, None] * sim.vel).sum(axis=0)
    cross = sim.pos[:, 0] * sim.vel[:, 1] - sim.pos[:, 1] * sim.vel[:, 0]
    return p, float(np.sum(sim.mass * cross + sim.inertia * sim.spin))


def test_linear_and_angular_momentum_conserved_to_round_off():
    sim = _cluster()
    p0, l0 = _momenta(sim)
    sim.run(5000)
    p1, l1 = _momenta(sim)
    p_scale = np.abs(sim.mass[:, None] * sim.vel).sum()
    l_scale = np.sum(np.abs(sim.inertia * sim.spin)) + np.sum(
        sim.mass * np.hypot(*sim.pos.T) * np.hypot(*sim.vel.T))
    assert np.abs(p1 - p0).max() < 1e-12 * p_scale
    assert abs(l1 - l0) < 1e-12 * l_scale


def test_energy_drift_below_1e3_over_10000_steps():
    sim = _cluster()
    sim.dt = sim.critical_timestep()
    energy = []
    v_prev = sim.vel.copy()
    w_prev = sim.spin.copy()
    for _ in range(10000):
        pos, rot = sim.pos.copy(), sim.rot.copy()
        sim.run(1)
        # leapfrog: elastic energy at x^n with the shear state computed there,
        # kinetic energy with v^n = mean of the half-step velocities around it
        u = bonded_strain_energy(pos, rot, sim.rad, sim.fj)
        k = kinetic_energy(sim.mass, sim.inertia, 0.5 * (v_prev + sim.vel),
                           0.5 * (w_prev + sim.spin))
        energy.append(u + k)
        v_prev, w_prev = sim.vel.copy(), sim.spin.copy()
    energy = np.array(energy)
    e0 = energy[:500].mean()
    drift = abs(energy[-500:].mean() - e0) / e0
    assert drift < 1e-3
    # leapfrog conserves a shadow energy; the measured one oscillates by
    # O((omega dt)^2), about 10 % at 0.7 of the stability limit, and must not grow
    assert np.ptp(energy) / e0 < 0.15
    assert np.ptp(energy[-2000:]) < 1.5 * np.ptp(energy[:2000])


def test_local_damping_rebound_speed():
    """A disc hitting a wall with local damping alpha leaves at
    v0 sqrt((1 - alpha) / (1 + alpha)): stiffness k(1+alpha) in, k(1-alpha) out."""
    from dem_core.simulation import Simulation
    alpha = 0.7
    mat = material(damping=alpha)
    r = 0.5e-3
    sim = Simulation(np.array([[0.0, 2 * r]]), np.array([r]), np.zeros(1, np.int8), mat)
    sim.add_wall("floor", (0.0, r), (0.0, 1.0))
    v0 = 0.1
    sim.vel[0, 1] = -v0
    sim.dt = 0.01 * np.sqrt(sim.mass[0] / (2 * mat.platen_emod()))
    sim.run(int(0.9 * r / v0 / sim.dt))          # approach without contact
    for _ in range(20000):
        sim.run(1)
        if sim.pos[0, 1] - r > r + 1e-9 and sim.vel[0, 1] > 0:
            break
    expected = v0 * np.sqrt((1 - alpha) / (1 + alpha))
    assert abs(sim.vel[0, 1] - expected) < 0.01 * expected
