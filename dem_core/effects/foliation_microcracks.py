"""Pre-existing foliation-parallel microcracks, open at genesis."""
import math

import numpy as np

from dem_core.kernels.flat_joint import UNBONDED
from dem_core.effects.base import Effect, changed, orientation_cos
from dem_core.parameters import Parameter


class FoliationMicrocracks(Effect):
    name = "foliation_microcracks"
    conflicts = ("weak_bedding",)
    summary = ("Pre-existing foliation-parallel microcracks: a fraction of the contacts "
               "whose interface lies within 30 deg of the foliation plane are unbonded at "
               "genesis and open by APERTURE_RATIO of their half-width, so they carry no "
               "load until closed. Load across the foliation (0 deg) must close them, which "
               "softens the rock most there; along the foliation they are barely loaded.")
    reference = ("Nasseri MHB, Rao KS, Ramamurthy T (2003) Anisotropic strength and "
                 "deformational behavior of Himalayan schists. Int J Rock Mech Min Sci "
                 "40:3-23; Kranz RL (1983) Microcracks in rocks: a review. Tectonophysics "
                 "100:449-480")
    parameters = (Parameter("fraction", 0.0, 0.0, 1.0, "1",
                            "share of the foliation-parallel contacts that are cracked"),)
    APERTURE_RATIO = 0.005
    WITHIN_DEG = 30.0

    def apply_joints(self, fj, ctx, values):
        if self.is_off(values):
            return fj
        # the interface is parallel to the foliation when its normal is across it
        across = orientation_cos(fj, ctx) <= math.sin(math.radians(self.WITHIN_DEG))
        cracked = across & (ctx.draws(self.name, len(fj)) < values["fraction"])
        state = fj.state.copy()
        state[cracked] = UNBONDED
        g0 = np.where(cracked, fj.g0 - self.APERTURE_RATIO * fj.rbar, fj.g0)
        return changed(fj, state=state, g0=g0)
