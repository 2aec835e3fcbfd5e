"""What to measure next: the tests a lab could add, ranked by what each would
tell the diagnosis, from the sensitivities it already has.

A candidate is one of three things:

- a test point (test, angle, confinement, slenderness) not yet measured: a
  standard specimen, or a UCS specimen as high as wide (SHORT), whose ends'
  friction a standard one hardly feels. It brings every quantity of its kind
  the measurements have (a UCS test gives its peak and its modulus). Its
  sensitivities are either measured there (``computed``: the diagnosis runs
  the model, its knobs and the three leading candidates at every candidate
  point on one packing) or interpolated from the measured points of the same
  quantity and specimen shape (pipeline.loop.plan_points), so a short
  specimen only where short ones were measured; a point no measurement
  brackets is not offered, and a signature that peaks between two measured
  angles (a plane of weakness near 45 + phi / 2 deg) is not seen. Its sigma
  is the pooled one of its test, quantity and shape relative to the model
  value (the standard specimens' where no specimen of its shape was
  measured), so it is assumed measured like the others;
- REPLICATES more specimens at a measured point: the measured part of its
  residuals' variance falls from n specimens' mean to n + REPLICATES';
- the model on twice its packings (no lab work): the model's part of every
  residual's variance halves. Where that part dominates, more specimens
  tell little and this tells most.

The last two have the diagnosis' own sensitivities; each adds the difference
of the inverse variances as information.

A candidate that adds less than NEGLIGIBLE_CHI2 or NEGLIGIBLE_GAIN by the
ranking's criterion is not offered; when none adds more, the plan is empty
and says how many it weighed.

Things a test can do:

- shrink the standard error of the leading candidate's size (its first
  parameter, fitted jointly with the knobs): the information the test adds
  to the linearised fit, x x' / sigma^2 per quantity; of a named effect, with
  every one of its parameters free, and where one of them these data do not
  determine, that one's (so that it can be sized);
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
could reveal any of them); when an effect is named, by its standard error, or
by that of its first parameter these data do not determine. A rival to
separate from explains the misfit, or part of it, in its own right.
"""
import math

import numpy as np

from pipeline.loop.ranking import ALPHA
from pipeline.loop.plan_points import candidates, interpolated, quantities_of
from pipeline.loop.trials import row_unit
from pipeline.spec.points import SLENDERNESS

SHOWN = 3
REPLICATES = 3          # the specimens a lab adds at a measured point: one more set
# share of a column's information left after projecting out the others below
# which the others mimic it (rounding of exactly aliased columns is ~1e-16)
ALIASED_INFO = 1e-10
# below these a test adds nothing worth measuring: a chi-square of a tenth of
# one degree of freedom, a standard error 0.1 % smaller
NEGLIGIBLE_CHI2 = 0.1
NEGLIGIBLE_GAIN = 1e-3


def leading(ranking, verdict, k=3):
    """{effect: its columns the plan weighs} of the ``k`` leading candidates:
    those its size is scored on, and every one of the effect the ``verdict``
    names (so that a parameter these data do not determine can be sized);
    {} when the first has no size."""
    if not ranking or not ranking[0]["determined"][0]:
        return {}
    return {r["effect"]: list(range(len(r["determined"])))
            if r["effect"] == verdict.get("effect") else
            [j for j, d in enumerate(r["determined"]) if d] or [0] for r in ranking[:k]}


def to_size(ranking, verdict):
    """The column of the named effect's first parameter these data neither
    determine nor size (ranking.sized), or None (no effect named, or none is
    left)."""
    if not ranking or ranking[0]["effect"] != verdict.get("effect"):
        return None
    row = ranking[0]
    pinned = row.get("sized") or [False] * len(row["determined"])
    return next((j for j, (d, s) in enumerate(zip(row["determined"], pinned))
                 if not d and not s), None)


def next_tests(diagnosis, confinements=(), shown=SHOWN, computed=None):
    """The ``shown`` best tests to add, each a dict: kind ("new": a test point
    not measured; "specimens": more at a measured one; "packings": the model's
    at every measured point), test,
    angle_deg, confinement_mpa, slenderness, quantities, ``specimens`` (added
    at a measured point) or ``packings`` (the model's, per point), the
    leading parameter's standard error before and after, each leading
    candidate's (``se``), the mean relative gain in their standard errors, the
    separation of the two leading candidates, the lack of fit it would add if
    the leading one is real at its implied size (``lack_of_fit_rise``,
    chi-square), and the criterion they are ranked by.
    Empty when no candidate effect is sized.
    ``computed``: {(test, angle, confinement, slenderness): [(quantity, vector)]} measured
    at candidate points (vector: model value, relative sigma, knob columns,
    the leading candidates' columns), used instead of interpolation."""
    ranking = diagnosis["ranking"]
    cols = leading(ranking, diagnosis["verdict"])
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
    # a rival is one that explains the misfit, or part of it, in its own
    # right: one whose size lies outside its range is no alternative
    rival = len(names) > 1 and ranking[1]["p_value"] <= ALPHA and ranking[1][
        "verdict"].startswith("explains")
    separate = len(names) > 1 and not undecided and (
        rival or lead.get("aliased", False) or bool(lead["indistinct"]))
    # the parameter whose standard error the plan reports: the named effect's
    # first undetermined one where the plan sizes it, else the leading
    # candidate's first
    sized = None if separate or undecided else to_size(ranking, diagnosis["verdict"])
    target = p + (0 if sized is None else cols[names[0]].index(sized))
    # the errors are the coordinates' (pipeline.loop.trials); reported in values
    unit = {n: row_unit(next(r for r in ranking if r["effect"] == n), cols[n][0]) for n in names}
    unit_target = row_unit(lead, cols[names[0]][target - p])
    sized_se0 = _se(info0[names[0]], target) * unit_target

    def weighed(where, quantities, rows):
        """The entry of a candidate adding ``rows`` [(vector, weight)]: the
        vector's columns enter the information weighted by ``weight``, the
        inverse variance they add."""
        info = {n: m.copy() for n, m in info0.items()}
        sep = 0.0
        for v, w in rows:
            for n in names:
                x = np.concatenate([v[2:2 + p], v[at[n]]])
                info[n] += w * np.outer(x, x)
            if len(names) > 1:
                pred = [np.concatenate([v[2:2 + p], v[at[n]]]) @ fits[n] for n in names[:2]]
                sep += w * (pred[0] - pred[1]) ** 2
        se = {n: _se(info[n], p) for n in names}
        return dict(where, quantities=quantities,
                    parameter=lead["parameters"][cols[names[0]][target - p]]["name"]
                    if "parameters" in lead else None,
                    se_before=sized_se0, se_after=_se(info[names[0]], target) * unit_target,
                    se={n: (se0[n] * unit[n], se[n] * unit[n]) for n in names},
                    gain=float(np.mean([_gain(se0[n], se[n]) for n in names])),
                    separation=float(sep),
                    lack_of_fit_rise=_signal(info[names[0]], p, size) - signal0)

    out = []
    for test, angle, conf, shape in (computed or candidates(points, confinements)):
        rows = computed[(test, angle, conf, shape)] if computed else [
            (q, interpolated(points, vectors, sigma, test, angle, conf, q, shape))
            for q in quantities_of(points, test)]
        rows = [(q, v) for q, v in rows if v is not None and v[0] != 0 and np.isfinite(v).all()]
        if rows:
            out.append(weighed(dict(kind="new", test=test, angle_deg=angle,
                                    confinement_mpa=conf, slenderness=shape),
                               [q for q, _ in rows],
                               [(v, 1.0 / (v[1] * abs(v[0])) ** 2) for _, v in rows]))
    split = {}
    if all("sigma_measured" in q for q in points):
        more = repeated(points, sigma, vectors, weighed)
        out += more
        split = dict(repeated=len(more) - 1, model_share=float(
            np.mean(np.array([q["sigma_model"] for q in points]) ** 2 / sigma ** 2)))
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
        criterion = (f"shrink the standard error of {names[0]}" if sized is None else
                     f"size {names[0]}'s {lead['parameters'][sized]['name']}, which these "
                     "data do not determine")
    out.sort(key=lambda t: -value(t))
    # a test that adds nothing by the criterion is no recommendation
    useful = [t for t in out if value(t) >= floor]
    return dict(criterion=criterion, effects=names, tests=useful[:shown],
                sized=None if sized is None else lead["parameters"][sized]["name"],
                offered=sum(t["kind"] == "new" for t in out),
                sensitivities="computed" if computed else "interpolated", **split)


def repeated(points, sigma, vectors, weighed):
    """The candidates at the measured points: REPLICATES more specimens at
    each, and the model on twice its packings at all. More specimens shrink
    the measured part of a residual's variance (n specimens' mean to n + k
    specimens'), more packings the model's (N packings' mean to 2N's); the
    other part stays. The information they add is the difference of the
    inverse variances."""
    var = sigma ** 2
    out = []
    groups = {}
    for i, q in enumerate(points):
        # a Brazilian test's confinement is nan, which equals nothing
        key = (q["test"], q["angle_deg"], repr(q["confinement_mpa"]),
               q.get("slenderness", SLENDERNESS))
        groups.setdefault(key, []).append(i)
    for (test, angle, _, shape), idx in groups.items():
        rows = []
        for i in idx:
            lab, n = points[i]["sigma_measured"] ** 2, max(points[i]["specimens"], 1)
            rows.append((vectors[i], _added(var[i], var[i] - lab + lab * n / (n + REPLICATES))))
        out.append(weighed(dict(kind="specimens", test=test, angle_deg=angle,
                                confinement_mpa=points[idx[0]]["confinement_mpa"],
                                slenderness=shape, specimens=REPLICATES),
                           [points[i]["quantity"] for i in idx], rows))
    packings = max(q["packings"] for q in points)
    rows = [(vectors[i], _added(var[i], var[i] - q["sigma_model"] ** 2 / 2))
            for i, q in enumerate(points)]
    out.append(weighed(dict(kind="packings", test=None, angle_deg=None, confinement_mpa=None,
                            slenderness=None, packings=2 * packings),
                       list(dict.fromkeys(q["quantity"] for q in points)), rows))
    return out


def _added(before, after):
    """The inverse variance a smaller variance adds (0 where it is not smaller)."""
    return 1.0 / after - 1.0 / before if 0 < after < before else 0.0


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


def _se(info, k):
    """Standard error of column ``k`` (an effect's: after the knob columns)
    with every other column free: the inverse square root of what is left of
    its information once the others are projected out. A column the others
    mimic exactly has no size these tests can give (inf): the pseudo-inverse
    would invent a small, finite one."""
    others = [i for i in range(len(info)) if i != k]
    cross = info[k, others]
    left = info[k, k] - cross @ np.linalg.pinv(info[np.ix_(others, others)]) @ cross
    if left <= ALIASED_INFO * info[k, k]:
        return math.inf
    return 1.0 / math.sqrt(left)
