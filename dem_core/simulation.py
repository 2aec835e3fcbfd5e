"""A running DEM model: state arrays, walls, the cycle driver and the crack log."""
import math

import numpy as np

from dem_core.energy import kinetic_energy
from dem_core.flat_joints import FlatJoints, interface_stiffness
from dem_core.kernels import cycle as ck
from dem_core.kernels.flat_joint import flat_joint_forces
from dem_core.kernels.linear_contact import linear_forces, wall_forces
from dem_core.kernels.neighbors import linear_candidates, row_starts
from dem_core.material import family_arrays
from dem_core.timestep import critical_timestep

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
        self._walls = {}
        self._wall = {k: np.zeros((0, 2)) for k in ("p", "n", "v", "force")}
        self._wall.update({k: np.zeros(0) for k in ("kn", "ks", "mu", "r", "target", "len_fixed",
                                                   "vmax", "ierr")})
        self._wall.update({k: np.zeros(0, np.int64) for k in ("ncontact", "mode", "len_a", "len_b")})
        self._wall_fs = np.zeros((0, n))
        self._wall_start = np.zeros(1, np.int64)
        self._wall_disc = np.zeros(0, np.int32)
        self._wall_ref = np.zeros((0, 2))
        cap = max(4096, 2 * self._crack_margin())
        self._crack_f = np.zeros((cap, len(CRACK_FIELDS_F)))
        self._crack_i = np.zeros((cap, len(CRACK_FIELDS_I)), np.int64)
        self._n_cracks = np.zeros(1, np.int64)
        self._lin = (np.zeros(0, np.int32), np.zeros(0, np.int32), np.zeros(0), np.zeros(0),
                     np.zeros(0), np.zeros(0))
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
        li, lj, _, _, _, lfs = self._lin
        self._lin = linear_candidates(
            self.pos, self.rad, self.label, self.skin, self._fj_start, self.fj.j,
            self.fj.active, li, lj, lfs, self._fam["emod"], self._fam["kratio"],
            self._fam["friction"])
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
        w = self._wall
        lists = []
        for k in range(len(w["kn"])):
            near = self._wall_distance(k) - self.rad <= 2.0 * self.skin
            lists.append(np.flatnonzero(near).astype(np.int32))
            # a disc this far has not touched the wall in the last step
            self._wall_fs[k, ~near] = 0.0
        counts = [len(a) for a in lists]
        self._wall_start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        self._wall_disc = np.concatenate(lists) if lists else np.zeros(0, np.int32)
        self._wall_ref = w["p"].copy()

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
        w = self._wall
        self._walls[name] = len(w["kn"])
        for key, val in (("p", [point]), ("n", [nrm]), ("v", [[0.0, 0.0]]),
                         ("force", [[0.0, 0.0]])):
            w[key] = np.concatenate([w[key], np.asarray(val, float)])
        for key, val in (("kn", kn), ("ks", kn / kratio), ("mu", friction), ("r", radius),
                         ("target", 0.0),
                         ("len_fixed", 1.0), ("vmax", 0.0), ("ierr", 0.0)):
            w[key] = np.append(w[key], float(val))
        for key, val in (("ncontact", 0), ("mode", ck.VELOCITY), ("len_a", -1), ("len_b", -1)):
            w[key] = np.append(w[key], val).astype(np.int64)
        self._wall_fs = np.vstack([self._wall_fs, np.zeros((1, self.pos.shape[0]))])

    def set_wall_velocity(self, name, velocity):
        k = self._walls[name]
        self._wall["mode"][k] = ck.VELOCITY
        self._wall["v"][k] = velocity

    def set_wall_servo(self, name, stress, between=None, length=None, vmax=1.0):
        """Hold the wall's normal stress at ``stress`` [Pa, compression positive]
        over a length equal to the separation of the two walls named in
        ``between`` (updated every step) or the fixed ``length`` [m]."""
        k = self._walls[name]
        w = self._wall
        w["mode"][k] = ck.SERVO
        w["target"][k] = stress
        w["ierr"][k] = 0.0
        w["vmax"][k] = vmax
        if between is not None:
            w["len_a"][k], w["len_b"][k] = (self._walls[b] for b in between)
        else:
            w["len_a"][k] = w["len_b"][k] = -1
            w["len_fixed"][k] = length

    def wall_position(self, name):
        return self._wall["p"][self._walls[name]].copy()

    def wall_force(self, name):
        """Force the discs exert on the wall at the last step [N per m thickness]."""
        return self._wall["force"][self._walls[name]].copy()

    def wall_contacts(self, name):
        """Number of discs touching the wall at the last step."""
        return int(self._wall["ncontact"][self._walls[name]])

    # --------------------------------------------------------------- running
    def critical_timestep(self):
        sets = []
        if len(self.fj):
            kn, ks, kth = interface_stiffness(self.fj)
            a = self.fj.active.astype(bool)
            sets.append((self.fj.i[a], self.fj.j[a], kn[a], ks[a], kth[a]))
        li, lj, lkn, lks, _, _ = self._lin
        if len(li):
            sets.append((li, lj, lkn, lks, np.zeros_like(lkn)))
        extra = np.zeros(self.pos.shape[0])
        w = self._wall
        for k in range(len(w["kn"])):
            dist = self._wall_distance(k)
            extra += np.where(dist - self.rad < self.skin, w["kn"][k] + w["ks"][k], 0.0)
        return critical_timestep(self.mass, self.inertia, self.rad, sets, extra)

    def _wall_distance(self, k):
        """Distance of every disc centre from wall k's surface (into the specimen)."""
        w = self._wall
        if w["r"][k] == 0.0:
            return (self.pos - w["p"][k]) @ w["n"][k]
        return w["r"][k] - np.hypot(*(w["p"][k] + w["r"][k] * w["n"][k] - self.pos).T)

    def contact_forces(self, dt=None):
        """Evaluate every contact once at the current state without moving
        anything: shear histories advance by velocity x ``dt`` and bonds may
        break, exactly as in a cycle step. Returns (force, moment) copies."""
        dt = self.dt if dt is None else dt
        self._rebuild_walls()               # the caller may have moved discs
        fj, (li, lj, lkn, lks, lmu, lfs), w = self.fj, self._lin, self._wall
        self.force[:] = 0.0
        self.moment[:] = 0.0
        flat_joint_forces(self.pos, self.vel, self.rot, self.spin, self.rad, self.force,
                          self.moment, fj.i, fj.j, fj.g0, fj.th0, fj.rbar, fj.kn, fj.ks,
                          fj.sigb, fj.cb, fj.tanphi, fj.mu, fj.family, fj.state, fj.fs,
                          fj.active, fj.kind, fj.jn, self.delete_gap_ratio, dt, self.step,
                          self.time,
                          self._crack_f, self._crack_i, self._n_cracks)
        linear_forces(self.pos, self.vel, self.spin, self.rad, self.force, self.moment,
                      li, lj, lkn, lks, lmu, lfs, dt)
        wall_forces(self.pos, self.vel, self.spin, self.rad, self.force, self.moment,
                    w["p"], w["n"], w["v"], w["r"], w["kn"], w["ks"], w["mu"], self._wall_fs,
                    self._wall_start, self._wall_disc, w["force"], w["ncontact"], dt)
        return self.force.copy(), self.moment.copy()

    def run(self, nsteps):
        """Advance ``nsteps`` steps; raise SimulationUnstable on blow-up."""
        if self.dt is None:
            self.dt = self.critical_timestep()
        fj, (li, lj, lkn, lks, lmu, lfs), w = self.fj, self._lin, self._wall
        half_skin2 = (0.5 * self.skin) ** 2
        max_step2 = (0.05 * float(self.rad.min())) ** 2
        self._rebuild_walls()               # the caller may have moved discs or walls
        done = 0
        while done < nsteps:
            status, k = ck.run_cycle(
                nsteps - done, self.step, self.time, self.dt, self.damping, half_skin2,
                max_step2, self.pos, self.vel, self.rot, self.spin, self.rad, self.mass,
                self.inertia, self.force, self.moment, self._ref_pos,
                fj.i, fj.j, fj.g0, fj.th0, fj.rbar, fj.kn, fj.ks, fj.sigb, fj.cb,
                fj.tanphi, fj.mu, fj.family, fj.state, fj.fs, fj.active, fj.kind, fj.jn,
                self.delete_gap_ratio, li, lj, lkn, lks, lmu, lfs,
                w["p"], w["n"], w["v"], w["r"], w["kn"], w["ks"], w["mu"], self._wall_fs,
                self._wall_start, self._wall_disc, self._wall_ref,
                w["force"], w["ncontact"], w["mode"], w["target"], w["len_a"],
                w["len_b"], w["len_fixed"], w["vmax"], w["ierr"], self.servo_gain,
                self.servo_integral_steps, self._crack_f, self._crack_i, self._n_cracks, self._crack_margin())
            done += k
            self.step += k
            self.time += k * self.dt
            if status == ck.UNSTABLE:
                raise SimulationUnstable(
                    f"unstable integration at step {self.step}: a disc moved more than "
                    "5 % of the smallest radius in one step")
            if status == ck.REBUILD:
                self.rebuild()
                li, lj, lkn, lks, lmu, lfs = self._lin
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
