"""Platen loading shared by all tests: ramped constant speed, history
recording, and the stop rule after peak."""
from dataclasses import dataclass, field
import time

import numpy as np


@dataclass(frozen=True)
class Loading:
    """How a test is driven.

    platen_speed : speed of each platen [m/s] (they approach at twice this).
    ramp_steps : steps over which the speed ramps up from zero (no shock).
    record_every : steps between history records.
    stop_fraction : stop once the stress falls below this fraction of peak
        (after cracking has begun).
    strain_limit : stop at this axial strain (platen travel / height) [-].
    max_steps : hard cap on loading steps.
    timestep_scale : multiplies the stable timestep; above about 1.3 the
        integration is unstable (kept for robustness checks).
    elastic_speedup : the platens run this many times faster until cracking
        starts (``onset_share`` of the flat joints have a broken element), then
        slow to ``platen_speed`` over ``ramp_steps``. Before cracking the
        specimen is linear elastic and its response does not depend on the
        speed (tests/physics); the rate-sensitive part runs at the slow speed.
    onset_share : see ``elastic_speedup``.
    """
    platen_speed: float = 0.01
    ramp_steps: int = 2000
    record_every: int = 100
    stop_fraction: float = 0.7
    strain_limit: float = 0.02
    max_steps: int = 3_000_000
    timestep_scale: float = 1.0
    elastic_speedup: float = 4.0
    onset_share: float = 5e-4

    def validate(self):
        if not 0 < self.platen_speed <= 10.0:
            raise ValueError(f"loading.platen_speed = {self.platen_speed!r} m/s is outside "
                             "the allowed range (0, 10]")
        if not 0 < self.stop_fraction < 1:
            raise ValueError(f"loading.stop_fraction = {self.stop_fraction!r} is outside "
                             "the allowed range (0, 1)")
        if not 0 < self.strain_limit <= 0.5:
            raise ValueError(f"loading.strain_limit = {self.strain_limit!r} is outside the "
                             "allowed range (0, 0.5]")
        if not 1 <= self.elastic_speedup <= 100:
            raise ValueError(f"loading.elastic_speedup = {self.elastic_speedup!r} is outside "
                             "the allowed range [1, 100]")
        if not 0 <= self.onset_share < 1:
            raise ValueError(f"loading.onset_share = {self.onset_share!r} is outside the "
                             "allowed range [0, 1)")
        if not 0 < self.timestep_scale <= 100:
            raise ValueError(f"loading.timestep_scale = {self.timestep_scale!r} is outside "
                             "the allowed range (0, 100]")
        return self

    def onset_cracks(self, bonds):
        """Cracks among ``bonds`` flat joints at which cracking counts as begun
        and the platens slow down (at least one)."""
        return max(1, self.onset_share * bonds)


@dataclass
class LabResult:
    """Outcome of one virtual test (SI units, compression positive).

    ``history`` holds equal-length arrays: step, time [s], axial_strain
    (platen travel over the height), axial_stress [Pa], top_stress and
    bottom_stress [Pa], lateral_strain, lateral_stress [Pa], cracks,
    kinetic_energy [J/m], platen_contacts (discs touching the top and bottom
    platens, mean); the compression tests add gauge_axial_strain and
    gauge_lateral_strain (the central gauge, dem_core.lab.gauge). ``cracks`` is the
    engine's crack log plus ``length`` [m]. ``final`` holds pos, rad, label
    at the end; ``initial_pos`` the positions before loading.
    """
    test: str
    angle_deg: float
    confinement: float
    geometry: dict
    history: dict
    cracks: dict
    final: dict
    initial_pos: np.ndarray
    stop_reason: str
    steps: int
    dt: float
    wall_time: float
    n_particles: int
    n_contacts: int
    info: dict = field(default_factory=dict)

    @property
    def peak_index(self):
        return int(np.argmax(self.history["axial_stress"]))

    @property
    def peak_stress(self):
        return float(self.history["axial_stress"][self.peak_index])


def bounds(sim):
    lo = (sim.pos - sim.rad[:, None]).min(axis=0)
    hi = (sim.pos + sim.rad[:, None]).max(axis=0)
    return lo, hi


def add_platens(sim, friction=0.0, jaw_radius=0.0, axis_x=0.0):
    """Rigid platens touching the top and bottom of the specimen: flat, or
    with ``jaw_radius`` [m] > 0 concave jaws whose apexes lie on the vertical
    line x = ``axis_x`` [m]. Returns the apexes' separation [m]."""
    lo, hi = bounds(sim)
    if jaw_radius > 0:
        lo[1], hi[1] = _jaw_apexes(sim, jaw_radius, axis_x)
    sim.add_wall("bottom", (axis_x, lo[1]), (0.0, 1.0), friction=friction, radius=jaw_radius)
    sim.add_wall("top", (axis_x, hi[1]), (0.0, -1.0), friction=friction, radius=jaw_radius)
    return hi[1] - lo[1]


def _jaw_apexes(sim, radius, axis_x):
    """Heights of the bottom and top jaw apexes at which each jaw just touches
    its first disc: the jaw is wider than the specimen's own curvature, so the
    disc it meets first need not be the highest (or lowest) one."""
    reach = radius - sim.rad
    dx = sim.pos[:, 0] - axis_x
    near = np.abs(dx) < reach
    rise = np.sqrt(reach[near] ** 2 - dx[near] ** 2)
    y = sim.pos[near, 1]
    return (y + rise).min() - radius, (y - rise).max() + radius


def platen_gap(sim):
    return sim.wall_position("top")[1] - sim.wall_position("bottom")[1]


def platen_speed(loading, step, onset):
    """Speed of each platen at loading ``step``: a ramp up to the elastic-stage
    speed, then, once cracking started at step ``onset``, a ramp down from the
    speed reached to ``loading.platen_speed``."""
    fast = loading.platen_speed * loading.elastic_speedup
    if onset is None:
        return fast * min(1.0, step / loading.ramp_steps)
    reached = fast * min(1.0, onset / loading.ramp_steps)
    down = fast - (fast - loading.platen_speed) * (step - onset) / loading.ramp_steps
    return max(loading.platen_speed, min(reached, down))


GAUGE_KEYS = ("gauge_axial_strain", "gauge_lateral_strain")


def any_crack(sim):
    return sim.n_cracks > 0


def drive(sim, loading, height0, width_fn, lateral_fn, failing=any_crack, gauge=None):
    """Drive the platens to failure and record the history.

    ``width_fn(sim)`` gives the length the platen force is spread over;
    ``lateral_fn(sim)`` gives (lateral_strain, lateral_stress);
    ``failing(sim)`` says whether the specimen has begun to fail, so that a
    stress drop ends the test (a drop before it is a rearrangement: seating,
    rolling, crushing under a platen); ``gauge(pos)``, when given, the
    interior's (axial, lateral) strain, recorded as ``gauge_axial_strain`` and
    ``gauge_lateral_strain``.
    Returns (history dict, stop reason, loading steps, wall time).
    """
    keys = ("step", "time", "axial_strain", "axial_stress", "top_stress", "bottom_stress",
            "lateral_strain", "lateral_stress", "cracks", "kinetic_energy", "platen_contacts")
    hist = {k: [] for k in keys + (GAUGE_KEYS if gauge else ())}
    peak = 0.0
    steps = 0
    onset = None                          # step at which cracking started
    onset_cracks = loading.onset_cracks(len(sim.fj))
    reason = "max_steps"
    t0 = time.perf_counter()
    while steps < loading.max_steps:
        if onset is None and sim.n_cracks >= onset_cracks:
            onset = steps
        v = platen_speed(loading, steps + 0.5 * loading.record_every, onset)
        sim.set_wall_velocity("top", (0.0, -v))
        sim.set_wall_velocity("bottom", (0.0, v))
        sim.run(loading.record_every)
        steps += loading.record_every
        width = width_fn(sim)
        top = sim.wall_force("top")[1] / width
        bottom = -sim.wall_force("bottom")[1] / width
        stress = 0.5 * (top + bottom)
        strain = (height0 - platen_gap(sim)) / height0
        lat_strain, lat_stress = lateral_fn(sim)
        for k, val in zip(keys, (sim.step, sim.time, strain, stress, top, bottom,
                                 lat_strain, lat_stress, sim.n_cracks, sim.kinetic_energy(),
                                 0.5 * (sim.wall_contacts("top")
                                        + sim.wall_contacts("bottom")))):
            hist[k].append(val)
        if gauge:
            for k, val in zip(GAUGE_KEYS, gauge(sim.pos)):
                hist[k].append(val)
        peak = max(peak, stress)
        if peak > 0 and stress < loading.stop_fraction * peak and failing(sim):
            reason = "post_peak"
            break
        if strain >= loading.strain_limit:
            reason = "strain_limit"
            break
    return ({k: np.asarray(v) for k, v in hist.items()}, reason, steps,
            time.perf_counter() - t0)


def crack_table(sim):
    """The crack log with each crack's segment length (one element)."""
    c = sim.cracks()
    c["length"] = 2.0 * sim.fj.rbar[c["contact"]] / sim.material.n_elements
    return c


def result(sim, test, angle, confinement, geometry, history, reason, steps, wall, pos0,
           **info):
    return LabResult(test=test, angle_deg=float(angle), confinement=float(confinement),
                     geometry=geometry, history=history, cracks=crack_table(sim),
                     final=dict(pos=sim.pos.copy(), rad=sim.rad.copy(),
                                label=sim.label.copy()),
                     initial_pos=pos0, stop_reason=reason, steps=steps, dt=sim.dt,
                     wall_time=wall, n_particles=len(sim.rad), n_contacts=len(sim.fj),
                     info=info)
