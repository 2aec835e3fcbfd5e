"""Weak bedding planes: the layer-crossing contacts weakened, partly smooth joints."""
import math

import numpy as np

from dem_core.kernels.flat_joint import SMOOTH
from dem_core.effects.base import Effect, changed
from dem_core.parameters import Parameter


class WeakBedding(Effect):
    name = "weak_bedding"
    # both redefine the bonds of the foliation-parallel interfaces
    conflicts = ("foliation_microcracks",)
    SMOOTH_WITHIN_DEG = 60.0
    summary = ("Weak bedding planes: the contacts that cross a mica-quartz layer "
               "interface get a fraction of the mica-quartz bond strength and their own "
               "sliding friction, and those whose centre line lies within 60 deg of the "
               "layering normal become smooth joints: their normal is the layering normal "
               "instead of the line of centres, so the discs slide along the bedding plane "
               "rather than climbing over one another. Strength falls most where shear on "
               "the bedding is largest, at intermediate angles.")
    reference = ("Mas Ivars D, Pierce ME, Darcel C et al. (2011) The synthetic rock mass "
                 "approach for jointed rock mass modelling. Int J Rock Mech Min Sci 48:219-244")
    parameters = (
        Parameter("strength_ratio", 1.0, 0.05, 1.0, "1",
                  "joint bond strength (tensile and cohesion) over the mica-quartz bond's; "
                  "1 leaves the flat joints in place"),
        Parameter("joint_friction", 0.5, 0.0, 1.5, "1",
                  "sliding friction coefficient on the bedding plane (used when "
                  "strength_ratio < 1)"),
    )

    def is_off(self, values):
        return values["strength_ratio"] == 1.0

    def apply_joints(self, fj, ctx, values):
        if self.is_off(values):
            return fj
        crossing = fj.family == 2
        normal = np.array([-ctx.layer_direction[1], ctx.layer_direction[0]])
        d = ctx.pos[fj.j] - ctx.pos[fj.i]
        proj = d @ normal
        # A pair side by side across the plane would slide straight into each
        # other along a smooth joint (PFC lets them pass through); here such
        # pairs (centre line more than SMOOTH_WITHIN_DEG off the normal) stay
        # flat joints, with the joint's strength and friction.
        aligned = np.abs(proj) >= math.cos(math.radians(self.SMOOTH_WITHIN_DEG)) * np.hypot(
            d[:, 0], d[:, 1])
        smooth = crossing & aligned
        side = np.where(proj >= 0.0, 1.0, -1.0)
        jn = np.where(smooth[:, None], side[:, None] * normal[None, :], fj.jn)
        r = values["strength_ratio"]
        return changed(
            fj, kind=np.where(smooth, SMOOTH, fj.kind).astype(np.int8), jn=jn,
            g0=np.where(smooth, np.abs(proj), fj.g0),
            sigb=np.where(crossing, r * fj.sigb, fj.sigb),
            cb=np.where(crossing, r * fj.cb, fj.cb),
            mu=np.where(crossing, values["joint_friction"], fj.mu))
