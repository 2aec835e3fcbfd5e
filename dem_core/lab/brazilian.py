"""Brazilian disc between flat rigid platens (reference 7.3)."""
import math

from dem_core.lab.loading import Loading, add_platens, drive, result


PLATEN_FRICTION = 0.1


def brazilian(sim, angle_deg, diameter, loading=Loading(strain_limit=0.05),
              platen_friction=PLATEN_FRICTION):
    """Load a bonded disc of ``diameter`` [m] across its vertical diameter.

    The history's axial_stress is the platen force per unit length over
    (pi D / 2), so that its peak is the Brazilian strength 2 F / (pi D t).
    A disc touches each flat platen at one particle at first; the two contacts
    are offset by about a particle size d, and frictionless platens let the
    couple roll the disc. Friction mu > d / D (as at the jaws of the ISRM test)
    prevents that; 0.1 is a steel-on-rock lower bound.
    """
    loading.validate()
    height0 = add_platens(sim, friction=platen_friction)
    sim.dt = sim.critical_timestep() * loading.timestep_scale
    pos0 = sim.pos.copy()
    spread = 0.5 * math.pi * diameter
    hist, reason, steps, wall = drive(sim, loading, height0, lambda s: spread,
                                      lambda s: (0.0, 0.0))
    geometry = dict(shape="disc", diameter=diameter, height=height0)
    return result(sim, "brazilian", angle_deg, 0.0, geometry, hist, reason, steps, wall, pos0,
                  platen_speed=loading.platen_speed, platen_friction=platen_friction)
