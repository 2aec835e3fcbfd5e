"""What to measure next: the tests a lab could add, ranked by what each would
tell the diagnosis, from the sensitivities it already has.

A candidate test is a point (test, angle, confinement, slenderness) not yet
measured: a standard specimen, or a UCS specimen as high as wide (SHORT),
whose ends' friction a standard one hardly feels. It brings every quantity of
its kind the measurements have (a UCS test gives its peak and its modulus).
Its sensitivities are either measured there
(``computed``: the diagnosis runs the model, its knobs and the three leading
candidates at every candidate point on one packing) or interpolated from the
measured points of the same quantity and specimen shape (so a short specimen
only where short ones were measured), linearly in the layering angle and,
for peak stresses, linearly in the confinement as a Mohr-Coulomb envelope is
(fitted over the confinements measured at that angle, and extrapolated to at
most EXTRAPOLATE times the largest). Interpolated, a point no measurement
brackets is not offered, and a signature that peaks between two measured
angles (a plane of weakness near 45 + phi / 2 deg) is not seen. A new
test's sigma is the pooled one of its test, quantity and shape relative to
the model value (the standard specimens' where no specimen of its shape was
measured), so it is assumed measured like the others.

A test that adds less than NEGLIGIBLE_CHI2 or NEGLIGIBLE_GAIN by the ranking's
criterion is not offered; when none adds more, the plan is empty and says how
many points it weighed (the signal then lies where the measurements already
are, and more specimens there, which it does not rank, are what is left).

Things a test can do:

- shrink the standard error of the leading candidate's size (its first
  parameter, fitted jointly with the knobs): the information the test adds
  to the linearised fit, x x' / sigma^2 per quantity;
- separate the two leading candidates: each fitted with the knobs, the two
  predict different values at the new point; ((pred_1 - pred_2) / sigma)^2
  is the chi-square by which the test would tell them apart (Atkinson and
  Fedorov's T-optimal design, 1975).

- raise the lack of fit, if the leading candidate is real at the size the
  data imply: the non-centrality the test adds to the lack-of-fit
  chi-square, what of the effect's signature there re-calibration cannot
  absorb.

The tests are ranked by separation when the two leading candidates both
explain the misfit or cannot be told apart; when nothing is missing at this
noise level but the leading candidate is significant on its own, by the
lack of fit it would add (the test most likely to decide the case); when
nothing is missing and no candidate stands out, by the mean relative gain in
the standard errors of the three leading candidates' sizes (a test that
could reveal any of them); when an effect is named, by its standard error.
"""
import math

import numpy as np

from pipeline.loop.ranking import ALPHA
from pipeline.spec.points import SLENDERNESS

EXTRAPOLATE = 2.0       # a peak stress at most this times the largest measured confinement
CANDIDATE_ANGLES = tuple(range(0, 91, 15))
SHOWN = 3
SHORT = 1.0             # the short specimen a lab would add: as high as wide
# share of a column's information left after projecting out the others below
# which the others mimic it (rounding of exactly aliased columns is ~1e-16)
ALIASED_INFO = 1e-10
# below these a test adds nothing worth measuring: a chi-square of a tenth of
# one degree of freedom, a standard error 0.1 % smaller
NEGLIGIBLE_CHI2 = 0.1
NEGLIGIBLE_GAIN = 1e-3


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


def leading(ranking, k=3):
    """{effect: the columns its size is scored on} of the ``k`` leading
    candidates, or {} when the first has no size."""
    if not ranking or not ranking[0]["determined"][0]:
        return {}
    return {r["effect"]: [j for j, d in enumerate(r["determined"]) if d] or [0]
            for r in ranking[:k]}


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


def next_tests(diagnosis, confinements=(), shown=SHOWN, computed=None):
    """The ``shown`` best tests to add, each a dict: test, angle_deg,
    confinement_mpa, quantities, the leading parameter's standard error before
    and after, each leading candidate's (``se``), the mean relative gain in
    their standard errors, the separation of the two leading candidates, the
    lack of fit it would add if the leading one is real at its implied size
    (``lack_of_fit_rise``, chi-square), and the criterion they are ranked by.
    Empty when no candidate effect is sized.
    ``computed``: {(test, angle, confinement, slenderness): [(quantity, vector)]} measured
    at candidate points (vector: model value, relative sigma, knob columns,
    the leading candidates' columns), used instead of interpolation."""
    ranking = diagnosis["ranking"]
    cols = leading(ranking)
    if not cols:
        return dict(criterion=None, tests=[])
    points = diagnosis["points"]
    sigma = np.array(diagnosis["sigma"])
    knobs = np.array(diagnosis["knob_sensitivity"]).T.reshape(len(points), -1)
    effects = {n: np.array(v).T.reshape(len(points), -1)[:, cols[n]]
               for n, v in diagnosis["effect_sensitivity"].items() if n in cols}
    names = list(cols)
    model = np.array([p["model"] for p in points])
    # per measured point: model value, relative sigma, knob and effect columns
    vectors = [np.concatenate([[model[i], sigma[i] / abs(model[i])], knobs[i]]
                              + [effects[n][i] for n in names]) for i in range(len(points))]
    p = knobs.shape[1]
    # where each candidate's columns sit in a vector
    at, start = {}, 2 + p
    for n in names:
        at[n] = slice(start, start + len(cols[n]))
        start += len(cols[n])
    residual = np.array(diagnosis["residual"]) / sigma
    info0, fits = {}, {}
    for n in names:
        x = np.column_stack([knobs, effects[n]]) / sigma[:, None]
        info0[n] = x.T @ x
        fits[n] = -np.linalg.pinv(x) @ residual
    se0 = {n: _se(info0[n], p) for n in names}
    lead = ranking[0]
    undecided = diagnosis["verdict"]["verdict"].startswith("nothing is missing")
    # a leading candidate significant on its own: the test that would most
    # raise the lack of fit if it is real, at the size the data imply
    suspect = undecided and diagnosis["verdict"].get("leading") == names[0]
    size = fits[names[0]][p:]
    signal0 = _signal(info0[names[0]], p, size)
    separate = len(names) > 1 and not undecided and (
        ranking[1]["p_value"] <= ALPHA or lead.get("aliased", False) or bool(lead["indistinct"]))
    out = []
    for test, angle, conf, shape in (computed or candidates(points, confinements)):
        rows = computed[(test, angle, conf, shape)] if computed else [
            (q, predicted_row(points, vectors, test, angle, conf, q, shape))
            for q in quantities_of(points, test)]
        rows = [(q, v) for q, v in rows if v is not None and v[0] != 0 and np.isfinite(v).all()]
        if not rows:
            continue
        info = {n: m.copy() for n, m in info0.items()}
        sep = 0.0
        for q, v in rows:
            s = v[1] * abs(v[0])
            for n in names:
                x = np.concatenate([v[2:2 + p], v[at[n]]]) / s
                info[n] += np.outer(x, x)
            if len(names) > 1:
                pred = [np.concatenate([v[2:2 + p], v[at[n]]]) @ fits[n] for n in names[:2]]
                sep += ((pred[0] - pred[1]) / s) ** 2
        se = {n: _se(info[n], p) for n in names}
        gain = float(np.mean([_gain(se0[n], se[n]) for n in names]))
        out.append(dict(test=test, angle_deg=angle, confinement_mpa=conf, slenderness=shape,
                        quantities=[q for q, _ in rows],
                        parameter=lead["parameters"][cols[names[0]][0]]["name"]
                        if "parameters" in lead else None,
                        se_before=se0[names[0]], se_after=se[names[0]],
                        se={n: (se0[n], se[n]) for n in names}, gain=gain,
                        separation=float(sep),
                        lack_of_fit_rise=_signal(info[names[0]], p, size) - signal0))
    if separate:
        value, floor = (lambda t: t["separation"]), NEGLIGIBLE_CHI2
        criterion = f"separate {names[0]} from {names[1]}"
    elif suspect:
        value, floor = (lambda t: t["lack_of_fit_rise"]), NEGLIGIBLE_CHI2
        criterion = (f"raise the lack of fit most if {names[0]} is real at the size these "
                     "data imply")
    elif undecided:
        value, floor = (lambda t: t["gain"]), NEGLIGIBLE_GAIN
        criterion = "sharpen the sizes of " + ", ".join(names)
    else:
        value, floor = (lambda t: _gain(t["se_before"], t["se_after"])), NEGLIGIBLE_GAIN
        criterion = f"shrink the standard error of {names[0]}"
    out.sort(key=lambda t: -value(t))
    # a test that adds nothing by the criterion is no recommendation
    useful = [t for t in out if value(t) >= floor]
    return dict(criterion=criterion, effects=names, tests=useful[:shown],
                offered=len(out), sensitivities="computed" if computed else "interpolated")


def _signal(info, p, size):
    """The lack of fit a real effect of ``size`` (its columns after the p knob
    columns) leaves once the knobs are re-fitted: its non-centrality,
    size' (I_ee - I_ek I_kk^+ I_ke) size, chi-square units."""
    kk, ke, ee = info[:p, :p], info[:p, p:], info[p:, p:]
    return float(size @ (ee - ke.T @ np.linalg.pinv(kk) @ ke) @ size)


def _gain(before, after):
    """log(before / after): inf where a test makes a size these data could
    not give determinable, 0 where neither can be given."""
    if not math.isfinite(after):
        return 0.0
    return math.log(before / after) if after > 0 else 0.0


def _se(info, p):
    """Standard error of the first effect column (after the p knob columns)
    with every other column free: the inverse square root of what is left of
    its information once the others are projected out. A column the others
    mimic exactly has no size these tests can give (inf): the pseudo-inverse
    would invent a small, finite one."""
    others = [i for i in range(len(info)) if i != p]
    cross = info[p, others]
    left = info[p, p] - cross @ np.linalg.pinv(info[np.ix_(others, others)]) @ cross
    if left <= ALIASED_INFO * info[p, p]:
        return math.inf
    return 1.0 / math.sqrt(left)
