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
    version = 3
    summary = ("Weak bedding planes: the contacts that cross a mica-quartz layer "
               "interface get a fraction r of the mica-quartz bond strength, and a share "
               "(1 - r) / 0.95 of them, drawn once per packing, becomes the bedding joint: "
               "their shear strength is r c_b plus the joint's friction times the normal "
               "compression, and that friction is also their sliding friction once "
               "broken; those whose centre line lies "
               "within 60 deg of the layering normal become smooth joints, whose normal is "
               "the layering normal instead of the line of centres, so the discs slide "
               "along the bedding plane rather than climbing over one another. The weaker "
               "the bedding, the more of it is a through-going joint, so the effect fades "
               "out continuously as r approaches 1. Strength falls most where shear on the "
               "bedding is largest, at intermediate angles.")
    reference = ("Mas Ivars D, Pierce ME, Darcel C et al. (2011) The synthetic rock mass "
                 "approach for jointed rock mass modelling. Int J Rock Mech Min Sci 48:219-244")
    parameters = (
        Parameter("strength_ratio", 1.0, 0.05, 1.0, "1",
                  "bond strength (tensile and cohesion) of the layer-crossing contacts over "
                  "the mica-quartz bond's; it also sets the jointed share (1 - r) / 0.95 of "
                  "the interface (all of it at 0.05, none at 1)"),
        Parameter("joint_friction", 0.5, 0.0, 1.5, "1",
                  "friction coefficient of the bedding joint: the slope of its bonded "
                  "contacts' shear strength against normal stress, and their sliding "
                  "friction once broken"),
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
        # the share of the interface that is a through-going joint grows as the
        # bedding weakens, so the effect fades out continuously towards r = 1
        r = values["strength_ratio"]
        share = (1.0 - r) / (1.0 - self.parameters[0].lo)
        jointed = crossing & (ctx.draws(self.name, len(fj)) < share)
        smooth = jointed & aligned
        side = np.where(proj >= 0.0, 1.0, -1.0)
        jn = np.where(smooth[:, None], side[:, None] * normal[None, :], fj.jn)
        return changed(
            fj, kind=np.where(smooth, SMOOTH, fj.kind).astype(np.int8), jn=jn,
            g0=np.where(smooth, np.abs(proj), fj.g0),
            sigb=np.where(crossing, r * fj.sigb, fj.sigb),
            cb=np.where(crossing, r * fj.cb, fj.cb),
            # Jaeger's plane has one friction, before and after it slips: with the
            # matrix bond's friction angle the peak on the plane would barely feel
            # the joint's, and its strength minimum would not move with it
            tanphi=np.where(jointed, values["joint_friction"], fj.tanphi),
            mu=np.where(jointed, values["joint_friction"], fj.mu))
