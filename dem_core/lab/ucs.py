"""Uniaxial compression between rigid frictionless platens (ISRM 1979)."""
import numpy as np

from dem_core.lab.gauge import Gauge, central_region
from dem_core.lab.loading import Loading, add_platens, bounds, drive, result


def side_lateral_strain(pos0, pos, left, right, width0):
    """Lateral strain (compression positive) from the mean horizontal
    displacement of the discs along the left and right sides."""
    grow = (pos[right, 0] - pos0[right, 0]).mean() - (pos[left, 0] - pos0[left, 0]).mean()
    return -grow / width0


def side_discs(pos, rad, lo, hi, share=0.6):
    """Discs within one largest diameter of each side, in the middle ``share`` of
    the height (away from the platens)."""
    band = 2.0 * rad.max()
    mid = np.abs(pos[:, 1] - 0.5 * (lo[1] + hi[1])) <= 0.5 * share * (hi[1] - lo[1])
    left = np.flatnonzero(mid & (pos[:, 0] - rad - lo[0] < band))
    right = np.flatnonzero(mid & (hi[0] - pos[:, 0] - rad < band))
    return left, right


def ucs(sim, angle_deg, loading=Loading(), platen_friction=0.0):
    """Uniaxial compressive test of a bonded specimen; returns a LabResult.

    ``lateral_strain`` is measured on the specimen's sides, the gauge strains
    over its central 60 %.
    """
    loading.validate()
    lo, hi = bounds(sim)
    width0 = hi[0] - lo[0]
    height0 = add_platens(sim, friction=platen_friction)
    sim.dt = sim.critical_timestep() * loading.timestep_scale
    pos0 = sim.pos.copy()
    left, right = side_discs(pos0, sim.rad, lo, hi)

    def lateral(s):
        return side_lateral_strain(pos0, s.pos, left, right, width0), 0.0

    hist, reason, steps, wall = drive(sim, loading, height0, lambda s: width0, lateral,
                                      gauge=Gauge(pos0, central_region(pos0, lo, hi)))
    geometry = dict(shape="rectangle", width=width0, height=height0)
    return result(sim, "ucs", angle_deg, 0.0, geometry, hist, reason, steps, wall, pos0,
                  platen_speed=loading.platen_speed)
