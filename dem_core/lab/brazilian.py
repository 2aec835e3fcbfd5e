"""Brazilian disc between rigid platens, flat or ISRM curved jaws (ISRM 1978)."""
import math

import numpy as np

from dem_core.lab.loading import Loading, add_platens, bounds, drive, result


PLATEN_FRICTION = 0.1
SPLIT_ZONE = 0.25     # radius of the central zone, over the diameter
JAWS = ("flat", "curved")
# ISRM (1978): the jaws' radius of curvature is 1.5 times the specimen's, so the
# load spreads over an arc of about 10 deg at failure instead of a point
ISRM_JAW_RADIUS = 1.5


def check_jaws(jaws, field="brazilian jaws"):
    """ValueError naming ``field`` unless ``jaws`` is one of JAWS."""
    if jaws not in JAWS:
        raise ValueError(f"{field} = {jaws!r} is not one of {', '.join(JAWS)}")


def central_cracks(sim, centre, radius, until_step=None):
    """Number of cracks within ``radius`` [m] of ``centre`` (formed by step
    ``until_step``, if given)."""
    c = sim.cracks()
    near = np.hypot(c["x"] - centre[0], c["y"] - centre[1]) < radius
    if until_step is not None:
        near &= c["step"] <= until_step
    return int(np.count_nonzero(near))


def brazilian(sim, angle_deg, diameter, loading=Loading(strain_limit=0.05),
              platen_friction=PLATEN_FRICTION, jaws="flat"):
    """Load a bonded disc of ``diameter`` [m] across its vertical diameter.

    The history's axial_stress is the platen force per unit length over
    (pi D / 2), so that its peak is the Brazilian strength 2 F / (pi D t).
    A disc touches each flat platen at one particle at first; the two contacts
    are offset by about a particle size d, and frictionless platens let the
    couple roll the disc. Friction mu > d / D (as at the jaws of the ISRM test)
    prevents that; 0.1 is a steel-on-rock lower bound.

    A load drop ends the test only once a crack has formed within
    SPLIT_ZONE x D of the centre, where the splitting crack starts: with
    finer particles the few discs under a platen crush at a small fraction of
    the splitting load, and the small drop that follows is not the disc's
    failure. The result's ``info`` counts the central cracks at the peak: none
    means the load peaked when the disc broke from a platen contact, so its
    peak is a contact strength, not the splitting (tensile) strength.

    ``jaws`` "curved" replaces the flat platens by the ISRM jaws (radius
    ISRM_JAW_RADIUS x D / 2): with particles much smaller than the disc, a
    flat platen loads one or two of them, which crush first; a jaw seats on
    the rim over a widening arc, as it does on a lab specimen.
    """
    loading.validate()
    check_jaws(jaws)
    lo, hi = bounds(sim)
    centre = 0.5 * (lo + hi)
    jaw_radius = ISRM_JAW_RADIUS * 0.5 * diameter if jaws == "curved" else 0.0
    height0 = add_platens(sim, friction=platen_friction, jaw_radius=jaw_radius,
                          axis_x=centre[0])
    sim.dt = sim.critical_timestep() * loading.timestep_scale
    pos0 = sim.pos.copy()
    spread = 0.5 * math.pi * diameter
    hist, reason, steps, wall = drive(sim, loading, height0, lambda s: spread,
                                      lambda s: (0.0, 0.0),
                                      lambda s: central_cracks(s, centre,
                                                               SPLIT_ZONE * diameter) > 0)
    geometry = dict(shape="disc", diameter=diameter, height=height0)
    k = int(np.argmax(hist["axial_stress"]))
    peak_step = int(hist["step"][k])
    half = int(np.argmax(hist["axial_stress"] >= 0.5 * hist["axial_stress"][k]))
    return result(sim, "brazilian", angle_deg, 0.0, geometry, hist, reason, steps, wall, pos0,
                  platen_speed=loading.platen_speed, platen_friction=platen_friction,
                  central_cracks_at_peak=central_cracks(sim, centre, SPLIT_ZONE * diameter,
                                                        peak_step),
                  platen_contacts_at_half_peak=float(hist["platen_contacts"][half]))
