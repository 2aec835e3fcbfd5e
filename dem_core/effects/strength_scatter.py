"""Heterogeneous bond strength: one Weibull factor per contact."""
import math

import numpy as np

from dem_core.effects.base import Effect, changed
from dem_core.parameters import Parameter


def weibull_shape(cov):
    """Weibull modulus m whose coefficient of variation is ``cov`` (bisection on
    CoV(m) = sqrt(G(1 + 2/m) / G(1 + 1/m)^2 - 1), decreasing in m)."""
    def cv(m):
        g1, g2 = math.gamma(1 + 1 / m), math.gamma(1 + 2 / m)
        return math.sqrt(g2 / g1 ** 2 - 1)
    lo, hi = 0.3, 1e4
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        if cv(mid) > cov:
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)


class StrengthScatter(Effect):
    name = "strength_scatter"
    version = 2
    summary = ("Heterogeneous bond strength: each contact's tensile strength and "
               "cohesion are multiplied by one Weibull-distributed factor of mean 1 and "
               "the given coefficient of variation, instead of one value per mineral pair. "
               "Weak bonds break early, so strength falls and specimens differ more.")
    reference = ("Potyondy DO, Cundall PA (2004) A bonded-particle model for rock. Int J "
                 "Rock Mech Min Sci 41:1329-1364 (strength distributions); Weibull W (1951) "
                 "J Appl Mech 18:293-297")
    parameters = (Parameter("cov", 0.0, 0.0, 1.0, "1",
                            "coefficient of variation of the bond strengths"),)

    def apply_joints(self, fj, ctx, values):
        if self.is_off(values):
            return fj
        m = weibull_shape(values["cov"])
        u = ctx.draws(self.name, len(fj))
        # libm per contact, not numpy's log1p and power: those are CPU-dispatched
        # (their AVX-512 code rounds differently), and where a stress comes within
        # a strength's last bit, the bond breaks on one CPU and not on another
        scale = math.gamma(1.0 + 1.0 / m)
        factor = np.array([math.pow(-math.log1p(-x), 1.0 / m) / scale for x in u.tolist()])
        return changed(fj, sigb=fj.sigb * factor, cb=fj.cb * factor)
