"""A running DEM model: state arrays, walls, the cycle driver and the crack log."""
import math

import numpy as np

from dem_core.energy import kinetic_energy
from dem_core.flat_joints import FlatJoints, interface_stiffness
from dem_core.kernels import cycle as ck
from dem_core.kernels.flat_joint import flat_joint_forces
from dem_core.kernels.groups import Controls, Cracks, Discs, Linear, Membrane
from dem_core.kernels.linear_contact import linear_forces, wall_forces
from dem_core.kernels.membrane import membrane_forces
from dem_core.kernels.neighbors import linear_candidates, row_starts
from dem_core.material import family_arrays
from dem_core.timestep import critical_timestep
from dem_core.walls import Walls

CRACK_FIELDS_F = ("time", "x", "y", "orientation")
CRACK_FIELDS_I = ("step", "contact", "element", "mode", "family")


class SimulationUnstable(RuntimeError):
    """The integration blew up (a disc moved too far in one step or became NaN)."""


class Simulation:
    """Discs of unit thickness with flat joints, linear contacts and rigid walls.

    Parameters
    ----------
    pos, rad : (n, 2) centres [m] and (n,) radii [m].
    label : (n,) mineral labels (0 mica, 1 quartz).
    material : Material; supplies density, damping and the linear-contact
        parameters of each family.
    flat_joints : FlatJoints or None.
    rot : (n,) initial rotations [rad], default zero.
    skin : candidate-list skin [m], default a quarter of the smallest radius.
    """

    def __init__(self, pos, rad, label, material, flat_joints=None, rot=None, skin=None):
        n = pos.shape[0]
        self.material = material
        self.pos = np.ascontiguousarray(pos, float).copy()
        self.rad = np.ascontiguousarray(rad, float).copy()
        self.label = np.ascontiguousarray(label, np.int8).copy()
        self.vel = np.zeros((n, 2))
        self.rot = np.zeros(n) if rot is None else np.asarray(rot, float).copy()
        self.spin = np.zeros(n)
        self.force = np.zeros((n, 2))
        self.moment = np.zeros(n)
        self._set_mass()
        self.fj = flat_joints if flat_joints is not None else FlatJoints.empty(material.n_elements)
        self._fj_start = row_starts(self.fj.i, n)
        self._fam = family_arrays(material)
        self.skin = 0.25 * float(self.rad.min()) if skin is None else float(skin)
        self.damping = material.damping
        self.delete_gap_ratio = 0.1
        self.servo_gain = 0.8
        self.servo_integral_steps = 500.0
        self.step = 0
        self.time = 0.0
        self.walls = Walls.none(n)
        self._membrane = _membrane(0.0, 0, 0, 1)
        cap = max(4096, 2 * self._crack_margin())
        self._crack_f = np.zeros((cap, len(CRACK_FIELDS_F)))
        self._crack_i = np.zeros((cap, len(CRACK_FIELDS_I)), np.int64)
        self._n_cracks = np.zeros(1, np.int64)
        self._lin = Linear(np.zeros(0, np.int32), np.zeros(0, np.int32), np.zeros(0),
                           np.zeros(0), np.zeros(0), np.zeros(0))
        self.rebuild()
        self.dt = None

    # ----------------------------------------------------------------- state
    def _set_mass(self):
        self.mass = self.material.density * math.pi * self.rad ** 2
        self.inertia = 0.5 * self.mass * self.rad ** 2

    def set_radii(self, rad):
        """Change radii (genesis only); mass and inertia follow."""
        self.rad[:] = rad
        self._set_mass()

    def _crack_margin(self):
        return int(min(max(len(self.fj) * self.material.n_elements, 1), 4096))

    def rebuild(self):
        """Rebuild the linear-contact candidate list, keeping shear histories."""
        lin = self._lin
        self._lin = Linear(*linear_candidates(
            self.pos, self.rad, self.label, self.skin, self._fj_start, self.fj.j,
            self.fj.active, lin.i, lin.j, lin.fs, self._fam["emod"], self._fam["kratio"],
            self._fam["interface_cn"], self._fam["interface_cs"], self._fam["friction"]))
        self._ref_pos = self.pos.copy()
        self._rebuild_walls()

    def _rebuild_walls(self):
        """Each wall's candidate discs: those within two skins of it. Built on
        entry to run and contact_forces (so whatever the caller changed, walls,
        radii or positions, is seen) and with the disc list. Until the next
        build a disc moves at most a skin (half a skin since the disc list's
        reference positions, which are at most half a skin from the positions
        now) and the cycle rebuilds once a wall has moved half a skin, so no
        other disc can reach a wall."""
        self.walls.rebuild_candidates(self.pos, self.rad, 2.0 * self.skin)

    # ----------------------------------------------------------------- walls
    def add_wall(self, name, point, normal, emod=None, kratio=1.0, friction=0.0, radius=0.0):
        """A rigid line through ``point`` with unit ``normal`` pointing into the
        specimen, or, with ``radius`` [m] > 0, a concave circular jaw of that
        radius whose apex is ``point`` (kernels.linear_contact.wall_forces).
        Disc-wall stiffness k_n = 2 E* (A = 2R, L = R, unit thickness)."""
        if not radius >= 0:
            raise ValueError(f"wall {name!r}: radius = {radius!r} m is outside the allowed "
                             "range [0, inf) (0 is a flat wall)")
        nrm = np.asarray(normal, float)
        nrm = nrm / np.hypot(*nrm)
        kn = 2.0 * (self.material.platen_emod() if emod is None else emod)
        self.walls.add(name, point, nrm, kn, kn / kratio, friction, radius)

    def set_wall_velocity(self, name, velocity):
        k = self.walls.names[name]
        self.walls.mode[k] = ck.VELOCITY
        self.walls.v[k] = velocity

    def set_wall_servo(self, name, stress, between=None, length=None, vmax=1.0):
        """Hold the wall's normal stress at ``stress`` [Pa, compression positive]
        over a length equal to the separation of the two walls named in
        ``between`` (updated every step) or the fixed ``length`` [m]."""
        w = self.walls
        k = w.names[name]
        w.mode[k] = ck.SERVO
        w.target[k] = stress
        w.ierr[k] = 0.0
        w.vmax[k] = vmax
        if between is not None:
            w.len_a[k], w.len_b[k] = (w.names[b] for b in between)
        else:
            self.set_servo_length(name, length)

    def set_servo_length(self, name, length):
        """Spread the servo wall's target stress over ``length`` [m] from now
        on, its servo state kept (a length that follows a moving boundary)."""
        w = self.walls
        k = w.names[name]
        w.len_a[k] = w.len_b[k] = -1
        w.len_fixed[k] = length

    def set_membrane(self, pressure, strips=None, bottom="bottom", top="top"):
        """A pressure-loaded flexible lateral boundary (dem_core.kernels.membrane)
        on both sides of the specimen between the walls ``bottom`` and ``top``:
        ``pressure`` [Pa] over ``strips`` strips of the height (default: the
        present ones, else one per mean disc diameter). Pressure 0 removes it."""
        if not pressure >= 0:
            raise ValueError(f"membrane pressure = {pressure!r} Pa is outside the allowed "
                             "range [0, inf)")
        m = self._membrane
        if strips is None:
            strips = m.left.shape[0] if m.pressure[0] > 0 else max(1, round(
                (self.walls.p[self.walls.names[top], 1]
                 - self.walls.p[self.walls.names[bottom], 1]) / (2.0 * self.rad.mean())))
        if not (isinstance(strips, int) and strips >= 1):
            raise ValueError(f"membrane strips = {strips!r} must be a whole number >= 1")
        self._membrane = _membrane(pressure, self.walls.names[bottom], self.walls.names[top],
                                   strips)

    def membrane_width(self):
        """Mean width between the membrane's two sides at the last step [m]."""
        return float(self._membrane.state[0])

    def membrane_force(self):
        """Force the membrane exerts on each side at the last step [N per m thickness]."""
        return float(self._membrane.state[1])

    def wall_position(self, name):
        return self.walls.p[self.walls.names[name]].copy()

    def wall_force(self, name):
        """Force the discs exert on the wall at the last step [N per m thickness]."""
        return self.walls.force[self.walls.names[name]].copy()

    def wall_contacts(self, name):
        """Number of discs touching the wall at the last step."""
        return int(self.walls.ncontact[self.walls.names[name]])

    # --------------------------------------------------------------- running
    def critical_timestep(self):
        sets = []
        if len(self.fj):
            kn, ks, kth = interface_stiffness(self.fj)
            a = self.fj.active.astype(bool)
            sets.append((self.fj.i[a], self.fj.j[a], kn[a], ks[a], kth[a]))
        lin = self._lin
        if len(lin.i):
            sets.append((lin.i, lin.j, lin.kn, lin.ks, np.zeros_like(lin.kn)))
        extra = np.zeros(self.pos.shape[0])
        w = self.walls
        for k in range(len(w)):
            dist = w.distance(k, self.pos)
            extra += np.where(dist - self.rad < self.skin, w.kn[k] + w.ks[k], 0.0)
        return critical_timestep(self.mass, self.inertia, self.rad, sets, extra)

    def _discs(self):
        return Discs(self.pos, self.vel, self.rot, self.spin, self.rad, self.mass,
                     self.inertia, self.force, self.moment, self._ref_pos)

    def _cracks(self):
        return Cracks(self._crack_f, self._crack_i, self._n_cracks)

    def contact_forces(self, dt=None):
        """Evaluate every contact once at the current state without moving
        anything: shear histories advance by velocity x ``dt`` and bonds may
        break, exactly as in a cycle step. Returns (force, moment) copies."""
        dt = self.dt if dt is None else dt
        self._rebuild_walls()               # the caller may have moved discs
        discs = self._discs()
        self.force[:] = 0.0
        self.moment[:] = 0.0
        flat_joint_forces(discs, self.fj.arrays(), self._cracks(), self.delete_gap_ratio, dt,
                          self.step, self.time)
        linear_forces(discs, self._lin, dt)
        walls = self.walls.arrays()
        wall_forces(discs, walls, dt)
        membrane_forces(discs, self._membrane, walls)
        return self.force.copy(), self.moment.copy()

    def run(self, nsteps):
        """Advance ``nsteps`` steps; raise SimulationUnstable on blow-up."""
        if self.dt is None:
            self.dt = self.critical_timestep()
        half_skin2 = (0.5 * self.skin) ** 2
        max_step2 = (0.05 * float(self.rad.min())) ** 2
        self._rebuild_walls()               # the caller may have moved discs or walls
        bonds = self.fj.arrays()
        done = 0
        while done < nsteps:
            # the groups are rebuilt each call: a rebuild or a grown buffer
            # replaces arrays
            ctl = Controls(self.step, self.time, self.dt, self.damping, half_skin2, max_step2,
                           self.delete_gap_ratio, self.servo_gain, self.servo_integral_steps,
                           self._crack_margin())
            status, k = ck.run_cycle(nsteps - done, ctl, self._discs(), bonds, self._lin,
                                     self.walls.arrays(), self._membrane, self._cracks())
            done += k
            self.step += k
            self.time += k * self.dt
            if status == ck.UNSTABLE:
                raise SimulationUnstable(
                    f"unstable integration at step {self.step}: a disc moved more than "
                    "5 % of the smallest radius in one step")
            if status == ck.REBUILD:
                self.rebuild()
            elif status == ck.REBUILD_WALLS:
                self._rebuild_walls()
            elif status == ck.CRACKS_FULL:
                self._grow_crack_buffer()
        return self

    def _grow_crack_buffer(self):
        cap = 2 * self._crack_f.shape[0]
        f = np.zeros((cap, self._crack_f.shape[1]))
        i = np.zeros((cap, self._crack_i.shape[1]), np.int64)
        n = self._crack_f.shape[0]
        f[:n] = self._crack_f
        i[:n] = self._crack_i
        self._crack_f, self._crack_i = f, i

    # --------------------------------------------------------------- outputs
    @property
    def n_cracks(self):
        return int(self._n_cracks[0])

    def cracks(self):
        """The crack log: one record per broken element, as a dict of arrays
        (time [s], x, y [m], orientation of the crack segment [rad], step,
        contact, element, mode (1 tension, 2 shear), family)."""
        n = min(self.n_cracks, self._crack_f.shape[0])
        out = {k: self._crack_f[:n, c].copy() for c, k in enumerate(CRACK_FIELDS_F)}
        out.update({k: self._crack_i[:n, c].copy() for c, k in enumerate(CRACK_FIELDS_I)})
        return out

    def kinetic_energy(self):
        return kinetic_energy(self.mass, self.inertia, self.vel, self.spin)


def _membrane(pressure, bottom, top, strips):
    return Membrane(np.array([float(pressure)]), int(bottom), int(top),
                    np.full(strips, -1, np.int64), np.full(strips, -1, np.int64),
                    np.zeros(strips), np.zeros(strips), np.zeros(2))
