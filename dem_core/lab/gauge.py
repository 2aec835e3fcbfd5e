"""A strain gauge over the specimen's interior, as ISRM measures E and nu away
from the platens and the free sides: the least-squares displacement gradient
of the discs in the central region."""
import numpy as np

CENTRAL_SHARE = 0.6


def central_region(pos, lo, hi, share=CENTRAL_SHARE):
    """Discs in the central ``share`` of the box [lo, hi] in both directions."""
    c = 0.5 * (lo + hi)
    half = 0.5 * share * (hi - lo)
    return np.flatnonzero(np.all(np.abs(pos - c) <= half, axis=1))


class Gauge:
    """Axial and lateral strain (compression positive) of the discs in
    ``region`` since ``pos0``: the fit u = a + b x + c y of each displacement
    component over them, so eps_axial = -du_y/dy and eps_lateral = -du_x/dx.
    The fit's pseudo-inverse is formed once; a reading is two small products."""

    def __init__(self, pos0, region):
        if len(region) < 3:
            raise ValueError(f"a strain gauge needs at least 3 discs, got {len(region)}")
        self.region = region
        self.p0 = pos0[region].copy()
        design = np.column_stack([np.ones(len(region)), self.p0])
        self._pinv = np.linalg.pinv(design)

    def __call__(self, pos):
        u = pos[self.region] - self.p0
        gx = self._pinv @ u[:, 0]
        gy = self._pinv @ u[:, 1]
        return -gy[2], -gx[1]
