"""Rigid walls as a struct of arrays, like the flat-joint table: one row per
wall, named for the lab drivers, with each wall's candidate discs."""
from dataclasses import dataclass, field

import numpy as np

from dem_core.kernels.cycle import VELOCITY
from dem_core.kernels.groups import WallArrays


def _rows(width=None, dtype=float):
    shape = (0,) if width is None else (0, width)
    return field(default_factory=lambda: np.zeros(shape, dtype))


@dataclass
class Walls:
    """Lines (``r`` 0) or concave circular jaws (``r`` > 0, apex at ``p``)
    with their unit normals ``n`` into the specimen, velocities, stiffnesses
    [N/m], friction, servo settings and the per-disc shear histories ``fs``
    (walls x discs). ``start``/``disc`` list each wall's candidate discs and
    ``ref`` the wall positions when the lists were built."""
    p: np.ndarray = _rows(2)
    n: np.ndarray = _rows(2)
    v: np.ndarray = _rows(2)
    r: np.ndarray = _rows()
    kn: np.ndarray = _rows()
    ks: np.ndarray = _rows()
    mu: np.ndarray = _rows()
    fs: np.ndarray = None
    start: np.ndarray = field(default_factory=lambda: np.zeros(1, np.int64))
    disc: np.ndarray = _rows(dtype=np.int32)
    ref: np.ndarray = _rows(2)
    force: np.ndarray = _rows(2)
    ncontact: np.ndarray = _rows(dtype=np.int64)
    mode: np.ndarray = _rows(dtype=np.int64)
    target: np.ndarray = _rows()
    len_a: np.ndarray = _rows(dtype=np.int64)
    len_b: np.ndarray = _rows(dtype=np.int64)
    len_fixed: np.ndarray = _rows()
    vmax: np.ndarray = _rows()
    ierr: np.ndarray = _rows()
    names: dict = field(default_factory=dict)

    @classmethod
    def none(cls, n_discs):
        return cls(fs=np.zeros((0, n_discs)))

    def __len__(self):
        return self.kn.shape[0]

    def arrays(self):
        """The kernels' view (shared arrays, no copies)."""
        return WallArrays(**{k: getattr(self, k) for k in WallArrays._fields})

    def add(self, name, point, normal, kn, ks, friction, radius):
        self.names[name] = len(self)
        for key, val in (("p", point), ("n", normal), ("v", (0.0, 0.0)),
                         ("force", (0.0, 0.0))):
            setattr(self, key, np.concatenate([getattr(self, key),
                                               np.asarray([val], float)]))
        for key, val in (("kn", kn), ("ks", ks), ("mu", friction), ("r", radius),
                         ("target", 0.0), ("len_fixed", 1.0), ("vmax", 0.0), ("ierr", 0.0)):
            setattr(self, key, np.append(getattr(self, key), float(val)))
        for key, val in (("ncontact", 0), ("mode", VELOCITY), ("len_a", -1), ("len_b", -1)):
            setattr(self, key, np.append(getattr(self, key), val).astype(np.int64))
        self.fs = np.vstack([self.fs, np.zeros((1, self.fs.shape[1]))])

    def distance(self, k, pos):
        """Distance of every disc centre from wall k's surface (into the specimen)."""
        if self.r[k] == 0.0:
            return (pos - self.p[k]) @ self.n[k]
        return self.r[k] - np.hypot(*(self.p[k] + self.r[k] * self.n[k] - pos).T)

    def rebuild_candidates(self, pos, rad, reach):
        """Each wall's candidate discs: those within ``reach`` of it. A disc
        farther away has not touched the wall in the last step, so its shear
        history there is cleared."""
        lists = []
        for k in range(len(self)):
            near = self.distance(k, pos) - rad <= reach
            lists.append(np.flatnonzero(near).astype(np.int32))
            self.fs[k, ~near] = 0.0
        counts = [len(a) for a in lists]
        self.start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        self.disc = np.concatenate(lists) if lists else np.zeros(0, np.int32)
        self.ref = self.p.copy()
