"""Brazilian disc between flat rigid platens (reference 7.3)."""
import math

from dem_core.lab.loading import Loading, add_platens, drive, result


def brazilian(sim, angle_deg, diameter, loading=Loading(strain_limit=0.05)):
    """Load a bonded disc of ``diameter`` [m] across its vertical diameter.

    The history's axial_stress is the platen force per unit length over
    (pi D / 2), so that its peak is the Brazilian strength 2 F / (pi D t).
    """
    loading.validate()
    height0 = add_platens(sim)
    sim.dt = sim.critical_timestep()
    pos0 = sim.pos.copy()
    spread = 0.5 * math.pi * diameter
    hist, reason, steps, wall = drive(sim, loading, height0, lambda s: spread,
                                      lambda s: (0.0, 0.0))
    geometry = dict(shape="disc", diameter=diameter, height=height0)
    return result(sim, "brazilian", angle_deg, 0.0, geometry, hist, reason, steps, wall, pos0,
                  platen_speed=loading.platen_speed)
