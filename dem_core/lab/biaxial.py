"""Biaxial ("triaxial" in 2D) test: servo lateral walls hold sigma_3 while the
platens load axially."""
import numpy as np

from dem_core.lab.loading import Loading, add_platens, bounds, drive, result

CONFINE_TOLERANCE = 0.02


def _lateral_stress(sim):
    height = sim.wall_position("top")[1] - sim.wall_position("bottom")[1]
    left = sim.wall_force("left")[0]
    right = -sim.wall_force("right")[0]
    return -0.5 * (left + right) / height


def _width(sim):
    return sim.wall_position("right")[0] - sim.wall_position("left")[0]


def biaxial(sim, angle_deg, confinement, loading=Loading(), platen_friction=0.0,
            max_confine_steps=200_000):
    """Confine isotropically to ``confinement`` [Pa], then load axially with the
    lateral servo on. The result's ``info`` reports how well sigma_3 held."""
    loading.validate()
    if not confinement > 0:
        raise ValueError(f"confinement = {confinement!r} Pa must be > 0 for a biaxial test "
                         "(use the UCS test for zero)")
    lo, hi = bounds(sim)
    height0 = add_platens(sim, friction=platen_friction)
    sim.add_wall("left", (lo[0], 0.0), (1.0, 0.0))
    sim.add_wall("right", (hi[0], 0.0), (-1.0, 0.0))
    sim.dt = sim.critical_timestep() * loading.timestep_scale
    vmax = 100.0 * loading.platen_speed     # crack bursts need fast walls
    for name, other in (("left", ("bottom", "top")), ("right", ("bottom", "top")),
                        ("bottom", ("left", "right")), ("top", ("left", "right"))):
        sim.set_wall_servo(name, confinement, between=other, vmax=vmax)
    confine_steps = 0
    while confine_steps < max_confine_steps:        # isotropic stage
        sim.run(loading.record_every)
        confine_steps += loading.record_every
        axial = 0.5 * (sim.wall_force("top")[1] - sim.wall_force("bottom")[1]) / _width(sim)
        if (abs(_lateral_stress(sim) / confinement - 1) < 0.5 * CONFINE_TOLERANCE
                and abs(axial / confinement - 1) < 0.5 * CONFINE_TOLERANCE
                and confine_steps >= loading.ramp_steps):
            break
    height_c = sim.wall_position("top")[1] - sim.wall_position("bottom")[1]
    width_c = _width(sim)
    pos0 = sim.pos.copy()

    def lateral(s):
        return -(_width(s) - width_c) / width_c, _lateral_stress(s)

    hist, reason, steps, wall = drive(sim, loading, height_c, _width, lateral)
    # the axial strain counts from the confined state; stresses are total stresses
    upto = int(np.argmax(hist["axial_stress"])) + 1
    err = np.abs(hist["lateral_stress"] / confinement - 1.0)
    geometry = dict(shape="rectangle", width=float(hi[0] - lo[0]), height=height0,
                    confined_width=width_c, confined_height=height_c)
    return result(sim, "triaxial", angle_deg, confinement, geometry, hist, reason, steps,
                  wall, pos0, platen_speed=loading.platen_speed,
                  confinement_steps=confine_steps,
                  confinement_error_to_peak=float(err[:upto].max()),
                  confinement_error_max=float(err.max()),
                  confinement_held=bool(err[:upto].max() <= CONFINE_TOLERANCE))
