"""Seeded radius-expansion genesis of rectangular and disc specimens
(Potyondy & Cundall 2004).

Discs are placed at random at reduced radii in a box of frictionless walls,
grown to their full size, then a radius-multiplier servo brings the isotropic
wall stress to a low target. The packing is what a seed means by "arrangement":
the same seed gives the same packing, bit for bit.
"""
from dataclasses import dataclass
import math

import numpy as np

from dem_core.kernels.placement import place_discs
from dem_core.material import FamilyParams, Material, welded_interface
from dem_core.simulation import Simulation

PACKING_EMOD = 1e9          # packing-stage contact modulus [Pa]
PACKING_POROSITY = 0.16     # 2D dense random discs
PACKING_STRESS = 1e5        # isotropic stress at bonding [Pa] (~0.1-1 % of UCS)
SERVO_SETTLE_STEPS = 1500


@dataclass(frozen=True)
class Packing:
    """An equilibrated, unbonded packing (SI units).

    ``shape`` is "rectangle" (``width`` x ``height``) or "disc" (``width`` =
    ``height`` = diameter); ``center`` is the specimen centre.
    """
    shape: str
    pos: np.ndarray
    rad: np.ndarray
    width: float
    height: float
    center: np.ndarray
    seed: int
    porosity: float
    stress: float
    steps: int

    @property
    def n(self):
        return self.rad.shape[0]


def _packing_material():
    fam = FamilyParams(emod=PACKING_EMOD, kratio=1.0, tensile_strength=1.0, cohesion=1.0,
                       friction_angle_deg=0.0, friction=0.0, bonded_fraction=0.0)
    return Material(fam, fam, welded_interface(fam), damping=0.7)


def _box(sim, width, height):
    sim.add_wall("bottom", (0.0, 0.0), (0.0, 1.0), emod=PACKING_EMOD)
    sim.add_wall("top", (0.0, height), (0.0, -1.0), emod=PACKING_EMOD)
    sim.add_wall("left", (0.0, 0.0), (1.0, 0.0), emod=PACKING_EMOD)
    sim.add_wall("right", (width, 0.0), (-1.0, 0.0), emod=PACKING_EMOD)


def wall_stress(sim, width, height):
    """Mean isotropic stress on the four box walls [Pa, compression positive]."""
    sx = 0.5 * (abs(sim.wall_force("left")[0]) + abs(sim.wall_force("right")[0])) / height
    sy = 0.5 * (abs(sim.wall_force("bottom")[1]) + abs(sim.wall_force("top")[1])) / width
    return 0.5 * (sx + sy)


def _nominal_timestep(sim):
    # linear packing contacts appear and vanish all the time: bound for six
    # contacts per disc of stiffness <= 2 E* (k_n + k_s, kratio 1) plus a wall
    m = sim.mass.min()
    return 0.8 * math.sqrt(m / (14.0 * PACKING_EMOD))


def _spatial_order(pos, cell):
    """Order discs along a serpentine of cell rows, so that neighbours in
    space are neighbours in memory (flat cost per particle at any size)."""
    row = np.floor((pos[:, 1] - pos[:, 1].min()) / cell).astype(np.int64)
    col = np.floor((pos[:, 0] - pos[:, 0].min()) / cell).astype(np.int64)
    col = np.where(row % 2 == 0, col, col.max() - col)
    return np.lexsort((pos[:, 0] * np.where(row % 2 == 0, 1, -1), col, row))


def pack_box(width, height, rmin, rmax, seed, porosity=PACKING_POROSITY,
             stress=PACKING_STRESS, max_servo_rounds=40):
    """Pack discs with radii uniform in [rmin, rmax] into a width x height box."""
    if not 0 < rmin <= rmax:
        raise ValueError(f"radii must satisfy 0 < rmin <= rmax, got rmin={rmin}, rmax={rmax}")
    mean_area = math.pi * (rmin ** 2 + rmin * rmax + rmax ** 2) / 3.0
    n = int(round((1.0 - porosity) * width * height / mean_area))
    if n < 4:
        raise ValueError(f"a {width} x {height} m box holds only {n} discs of radius "
                         f"{rmin}-{rmax} m")
    rng = np.random.default_rng(seed)
    rad = rng.uniform(rmin, rmax, n)
    start = 0.6 * rad
    pos = np.empty((n, 2))
    placed = 0
    for _ in range(50):           # candidates in chunks keep the memory small
        placed = place_discs(start, pos, placed, rng.random((4 * n, 2)), width, height,
                             2.0 * start.max())
        if placed == n:
            break
    else:
        raise RuntimeError(f"genesis: could not place {n} discs at reduced radii")
    sim = Simulation(pos, start, np.zeros(n, np.int8), _packing_material())
    _box(sim, width, height)
    sim.dt = _nominal_timestep(sim)
    steps = 0
    for f in np.linspace(0.6, 1.0, 21)[1:]:          # grow, letting the pack rearrange
        sim.set_radii(f * rad)
        sim.run(200)
        steps += 200
    sim.run(2000)
    steps += 2000
    scale = 1.0
    for _ in range(max_servo_rounds):                # radius-multiplier servo
        # velocities are zeroed and bonds installed flush afterwards, so the
        # pack only needs the right density and stress, not a full rest state
        p = wall_stress(sim, width, height)
        if abs(p - stress) < 0.05 * stress:
            break
        scale *= 1.0 + 0.5 * (stress - p) / PACKING_EMOD
        sim.set_radii(scale * rad)
        # near jamming the pack rearranges for a while after each change: read
        # too soon, its stress undershoots and the servo drifts (500 steps
        # left 2 of 4 tiny packings 10-30 % off the target)
        sim.run(SERVO_SETTLE_STEPS)
        steps += SERVO_SETTLE_STEPS
    order = _spatial_order(sim.pos, 2.0 * rmax)
    pos = sim.pos[order]
    rad = sim.rad[order]
    solid = np.sum(math.pi * rad ** 2)
    return pos, rad, 1.0 - solid / (width * height), wall_stress(sim, width, height), steps


def rectangle(width, height, rmin, rmax, seed, **kw):
    """A packed width x height rectangle; walls released afterwards by the caller."""
    pos, rad, por, p, steps = pack_box(width, height, rmin, rmax, seed, **kw)
    return Packing("rectangle", pos, rad, width, height,
                   np.array([0.5 * width, 0.5 * height]), int(seed), por, p, steps)


def disc(diameter, rmin, rmax, seed, **kw):
    """A disc carved from a packed square: the discs lying wholly inside it."""
    pos, rad, por, p, steps = pack_box(diameter, diameter, rmin, rmax, seed, **kw)
    c = np.array([0.5 * diameter, 0.5 * diameter])
    keep = np.hypot(*(pos - c).T) + rad <= 0.5 * diameter
    pos, rad = pos[keep], rad[keep]
    d = 2.0 * float(np.max(np.hypot(*(pos - c).T) + rad))
    return Packing("disc", pos, rad, d, d, c, int(seed), por, p, steps)
