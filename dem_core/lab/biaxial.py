"""Biaxial ("triaxial" in 2D) test: sigma_3 held on the sides while the
platens load axially.

The sides are either rigid servo walls or a membrane (dem_core.kernels.membrane:
the confining pressure acts on the discs that reach farthest out, so a
specimen may bulge or slide along its layers as it does in a triaxial cell).
"""
import numpy as np

from dem_core.lab.gauge import Gauge, central_region
from dem_core.lab.loading import Loading, add_platens, bounds, drive, platen_gap, result

CONFINE_TOLERANCE = 0.02
BOUNDARIES = ("walls", "membrane")


def check_boundary(boundary, field="boundary"):
    """ValueError naming ``field`` unless ``boundary`` is one of BOUNDARIES."""
    if boundary not in BOUNDARIES:
        raise ValueError(f"{field} = {boundary!r} is not one of {', '.join(BOUNDARIES)}")


class _Walls:
    """Rigid lateral walls whose servo holds sigma_3."""

    def __init__(self, sim, lo, hi, confinement, vmax):
        sim.add_wall("left", (lo[0], 0.0), (1.0, 0.0))
        sim.add_wall("right", (hi[0], 0.0), (-1.0, 0.0))
        for name in ("left", "right"):
            sim.set_wall_servo(name, confinement, between=("bottom", "top"), vmax=vmax)
        for name in ("bottom", "top"):
            sim.set_wall_servo(name, confinement, between=("left", "right"), vmax=vmax)

    def ramp(self, sim, share):
        """The servo walls approach the target at their own speed."""

    @staticmethod
    def width(sim):
        return sim.wall_position("right")[0] - sim.wall_position("left")[0]

    @staticmethod
    def stress(sim):
        left = sim.wall_force("left")[0]
        right = -sim.wall_force("right")[0]
        return -0.5 * (left + right) / platen_gap(sim)


class _Membrane:
    """The membrane's pressure ramps up; the platens servo to sigma_3 over
    the membrane's mean width, the width the axial stress is measured over
    (on a rough packing it is about 1 % less than the bounding width)."""

    def __init__(self, sim, lo, hi, confinement, vmax):
        self.confinement = confinement
        for name in ("bottom", "top"):
            sim.set_wall_servo(name, confinement, length=hi[0] - lo[0], vmax=vmax)

    def ramp(self, sim, share):
        width = sim.membrane_width()        # of the last step; set_membrane resets it
        sim.set_membrane(self.confinement * min(1.0, share))
        if width > 0:
            for name in ("bottom", "top"):
                sim.set_servo_length(name, width)

    @staticmethod
    def width(sim):
        return sim.membrane_width()

    @staticmethod
    def stress(sim):
        return sim.membrane_force() / platen_gap(sim)


def biaxial(sim, angle_deg, confinement, loading=Loading(), platen_friction=0.0,
            max_confine_steps=200_000, boundary="membrane"):
    """Confine isotropically to ``confinement`` [Pa], then load axially with
    sigma_3 held by the lateral ``boundary`` ("walls" or "membrane"). The
    result's ``info`` reports how well sigma_3 held."""
    loading.validate()
    if not confinement > 0:
        raise ValueError(f"confinement = {confinement!r} Pa must be > 0 for a biaxial test "
                         "(use the UCS test for zero)")
    check_boundary(boundary)
    lo, hi = bounds(sim)
    height0 = add_platens(sim, friction=platen_friction)
    vmax = 100.0 * loading.platen_speed     # crack bursts need fast walls
    sides = (_Walls if boundary == "walls" else _Membrane)(sim, lo, hi, confinement, vmax)
    sim.dt = sim.critical_timestep() * loading.timestep_scale
    confine_steps = 0
    while confine_steps < max_confine_steps:        # isotropic stage
        sides.ramp(sim, (confine_steps + loading.record_every) / loading.ramp_steps)
        sim.run(loading.record_every)
        confine_steps += loading.record_every
        axial = 0.5 * (sim.wall_force("top")[1] - sim.wall_force("bottom")[1]) / sides.width(sim)
        if (abs(sides.stress(sim) / confinement - 1) < 0.5 * CONFINE_TOLERANCE
                and abs(axial / confinement - 1) < 0.5 * CONFINE_TOLERANCE
                and confine_steps >= loading.ramp_steps):
            break
    height_c = platen_gap(sim)
    width_c = sides.width(sim)
    pos0 = sim.pos.copy()

    def lateral(s):
        return -(sides.width(s) - width_c) / width_c, sides.stress(s)

    lo_c, hi_c = bounds(sim)
    hist, reason, steps, wall = drive(sim, loading, height_c, sides.width, lateral,
                                      gauge=Gauge(pos0, central_region(pos0, lo_c, hi_c)))
    # the axial strain counts from the confined state; stresses are total stresses
    upto = int(np.argmax(hist["axial_stress"])) + 1
    err = np.abs(hist["lateral_stress"] / confinement - 1.0)
    geometry = dict(shape="rectangle", width=float(hi[0] - lo[0]), height=height0,
                    confined_width=width_c, confined_height=height_c)
    return result(sim, "triaxial", angle_deg, confinement, geometry, hist, reason, steps,
                  wall, pos0, platen_speed=loading.platen_speed, lateral_boundary=boundary,
                  confinement_steps=confine_steps,
                  confinement_error_to_peak=float(err[:upto].max()),
                  confinement_error_max=float(err.max()),
                  confinement_held=bool(err[:upto].max() <= CONFINE_TOLERANCE))
