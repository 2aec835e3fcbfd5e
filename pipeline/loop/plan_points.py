"""The test points a plan weighs, and a quantity's sensitivities at a point
not measured, interpolated from the measured ones (pipeline.loop.plan).

Interpolation is linear in the layering angle and, for peak stresses, linear
in the confinement as a Mohr-Coulomb envelope is (fitted over the
confinements measured at that angle, and extrapolated to at most EXTRAPOLATE
times the largest); a point no measurement brackets has none.
"""
import math

import numpy as np

from pipeline.spec.points import SLENDERNESS

EXTRAPOLATE = 2.0       # a peak stress at most this times the largest measured confinement
CANDIDATE_ANGLES = tuple(range(0, 91, 15))
SHORT = 1.0             # the short specimen a lab would add: as high as wide


def _shape(p):
    return p.get("slenderness", SLENDERNESS)


def _in_angle(points, angle):
    """Linear interpolation in angle of (angle, vector) pairs; None outside."""
    points = sorted(points, key=lambda p: p[0])
    angles = np.array([a for a, _ in points])
    if not angles[0] <= angle <= angles[-1]:
        return None
    vecs = np.array([v for _, v in points])
    return np.array([np.interp(angle, angles, vecs[:, j]) for j in range(vecs.shape[1])])


def predicted_row(points, vectors, test, angle, confinement, quantity,
                  slenderness=SLENDERNESS):
    """The vector of one quantity at a candidate point interpolated from the
    measured ``points`` (diagnosis point dicts) of its specimen shape and
    their ``vectors``; None when the measurements do not bracket it."""
    same_shape = [i for i, p in enumerate(points) if _shape(p) == slenderness]
    points, vectors = [points[i] for i in same_shape], [vectors[i] for i in same_shape]
    if quantity == "peak_stress" and test in ("ucs", "triaxial"):
        by_conf = {}
        for p, v in zip(points, vectors):
            if p["quantity"] == quantity and p["test"] in ("ucs", "triaxial"):
                by_conf.setdefault(p["confinement_mpa"], []).append((p["angle_deg"], v))
        at = {c: _in_angle(pts, angle) for c, pts in by_conf.items()}
        at = {c: v for c, v in at.items() if v is not None}
        if confinement in at:
            return at[confinement]
        if len(at) < 2 or not 0 <= confinement <= EXTRAPOLATE * max(at):
            return None
        c = np.array(sorted(at))
        slope, intercept = np.polyfit(c, np.array([at[k] for k in c]), 1)
        return intercept + slope * confinement
    same = [(p["angle_deg"], v) for p, v in zip(points, vectors)
            if p["test"] == test and p["quantity"] == quantity]
    return _in_angle(same, angle) if same else None


def interpolated(points, vectors, sigma, test, angle, confinement, quantity,
                 slenderness=SLENDERNESS):
    """predicted_row with the pooled relative sigma of its test and quantity
    (relative_sigma) in place of the interpolated one: extrapolated along the
    envelope, a relative sigma that falls with the confinement would run
    towards zero. None where either is."""
    vector = predicted_row(points, vectors, test, angle, confinement, quantity, slenderness)
    rel = relative_sigma(points, sigma, test, quantity, slenderness)
    if vector is None or rel is None:
        return None
    vector = vector.copy()
    vector[1] = rel
    return vector


def candidates(points, confinements=()):
    """Candidate tests (test, angle, confinement, slenderness) not yet measured."""
    measured = {(p["test"], p["angle_deg"], p["confinement_mpa"], _shape(p)) for p in points}
    tests = {p["test"] for p in points}
    confs = sorted({p["confinement_mpa"] for p in points if p["test"] == "triaxial"}
                   | {c for c in confinements if c > 0})
    if confs:
        confs.append(EXTRAPOLATE * max(confs))
    angles = sorted(set(CANDIDATE_ANGLES) | {p["angle_deg"] for p in points})
    out = []
    for t in sorted(tests | ({"triaxial"} if "ucs" in tests and confs else set())):
        for s in (SLENDERNESS, SHORT) if t == "ucs" else (SLENDERNESS,):
            for a in angles:
                for c in (confs if t == "triaxial" else [0.0 if t == "ucs" else math.nan]):
                    key = (t, float(a), c, s)
                    if not any(k[0] == t and k[1] == a and k[3] == s and (k[2] == c or (
                            math.isnan(c) and math.isnan(k[2]))) for k in measured):
                        out.append(key)
    return out


def _kind(test):
    return "ucs" if test == "triaxial" else test


def quantities_of(points, test):
    """The quantities a new ``test`` brings: those its kind has in the points."""
    return list(dict.fromkeys(p["quantity"] for p in points
                              if _kind(p["test"]) == _kind(test)))


def relative_sigma(points, sigma, test, quantity, slenderness=SLENDERNESS):
    """Pooled sigma / |model| of the measured points of a (test, quantity) on
    specimens of ``slenderness``, else on the standard ones."""
    for shape in dict.fromkeys((slenderness, SLENDERNESS)):
        rel = [(s / abs(p["model"])) ** 2 for p, s in zip(points, sigma)
               if p["test"] == test and p["quantity"] == quantity and p["model"]
               and _shape(p) == shape]
        if rel:
            return math.sqrt(sum(rel) / len(rel))
    return None
