"""Small specimens and materials built from first principles for the tests,
and the benchmark modules some tests check."""
import importlib
from pathlib import Path
import sys

import numpy as np

from dem_core.flat_joints import build_flat_joints
from dem_core.material import FamilyParams, Material, welded_interface
from dem_core.simulation import Simulation

GPa = 1e9
MPa = 1e6
UNBREAKABLE = dict(tensile_strength=1e12, cohesion=1e12)
BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def benchmark_module(name):
    """The module benchmarks/``name``.py; the scripts import one another as
    siblings, so their folder goes on the path."""
    if str(BENCHMARKS) not in sys.path:
        sys.path.insert(0, str(BENCHMARKS))
    return importlib.import_module(name)


def family(**kw):
    base = dict(emod=30 * GPa, kratio=2.0, tensile_strength=10 * MPa, cohesion=50 * MPa,
                friction_angle_deg=30.0, friction=0.5, bonded_fraction=1.0)
    base.update(kw)
    return FamilyParams(**base)


def material(**kw):
    fam_kw = {k: kw.pop(k) for k in list(kw) if k in FamilyParams.__dataclass_fields__}
    f = family(**fam_kw)
    return Material(f, f, welded_interface(f), **kw)


def bonded_cluster(pos, rad, mat, bonded=True, label=None):
    """Flat joints at every touching or overlapping pair, installed flush."""
    from dem_core.flat_joints import installation_pairs
    pos = np.asarray(pos, float)
    rad = np.asarray(rad, float)
    n = len(rad)
    label = np.zeros(n, np.int8) if label is None else np.asarray(label, np.int8)
    pi, pj, gaps = installation_pairs(pos, rad, 1e-12)
    draws = np.zeros((len(pi), 17)) if bonded else np.ones((len(pi), 17))
    fj = build_flat_joints(pos, rad, np.zeros(n), label, (pi, pj), gaps, draws, mat)
    return Simulation(pos, rad, label, mat, fj)


def disc_pair(r1=0.5e-3, r2=0.5e-3, bonded=True, **kw):
    """Two touching discs on the x axis: disc 0 at the origin, disc 1 to its right."""
    mat = material(**kw)
    return bonded_cluster([[0.0, 0.0], [r1 + r2, 0.0]], [r1, r2], mat, bonded)


def hexagonal_cluster(rings=2, r=0.5e-3):
    """Discs on a triangular lattice of spacing 2r within ``rings`` of the origin."""
    pts = []
    for a in range(-rings, rings + 1):
        for b in range(-rings, rings + 1):
            if abs(a + b) <= rings:
                pts.append([2 * r * (a + 0.5 * b), 2 * r * (np.sqrt(3) / 2) * b])
    return np.array(pts), np.full(len(pts), r)
