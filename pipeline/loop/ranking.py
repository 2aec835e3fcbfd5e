"""Which physical effect is missing? The statistics of the diagnosis.

On the measured points, with residuals r = model - measured and combined
standard deviations sigma (measurement and packing scatter), everything is
whitened, weighted by 1/sigma or, where the model's errors correlate between
points (pipeline.loop.noise), by the inverse Cholesky factor of the
residuals' covariance, so a residual at the noise level has size 1:

- the calibration knobs' sensitivities A (d model / d log knob) are projected
  out: what re-calibration could absorb is not evidence of missing physics;
- a lack-of-fit test of what is left against chi-square(n - p) says whether
  anything is missing at this noise level; where the sigmas are estimated
  (pooled scatter of packings and specimens, pipeline.loop.noise) with nu
  degrees of freedom, the statistic's null distribution is simulated from
  those estimates (simulated_tail; F(dof, nu) in the far tail the draws
  cannot resolve), which is what keeps the test's false-alarm rate at its
  level;
- each candidate effect's sensitivity signature S (d model / d parameter, one
  column per parameter, measured by switching it on to trial values) is
  projected the same way, U = P S. The joint least-squares fit of all its
  parameters gives their sizes with the covariance (U'U)^-1 (how well these
  measurements pin each down with the knobs free): standard errors, their
  correlation and the condition number of U; two parameters whose sizes
  correlate beyond INDISTINCT cannot be told apart from these data. The effect
  is scored on the parameters the data determine (its first, which switches it
  on, and each further one that adds significantly): the misfit their best
  sizes explain, dSS = (P y)' U (U'U)^-1 U' (P y), a chi-square(q) (or F(q, nu))
  under "not missing" for q of them (candidates are ordered by that tail), also tested
  against the misfit it leaves (partial F). The share of the misfit it
  explains and an aliasing index 1 - |U|^2 / |S|^2 (1: re-calibration
  mimics it entirely) come with it; an effect is "not identifiable" when it
  is strongly aliased and what is left of its signature explains nothing
  significant; a strongly aliased effect the data still demand is named with
  a warning: improve, a real re-run, confirms or refutes its size;
- after the best candidate the lack-of-fit test is repeated: if structure
  remains, no candidate explains the data, and one that explains a significant
  part of it is named as such.

The verdict over all candidates follows one rule (pipeline.loop.verdict).
"""
import math

import numpy as np
from scipy import stats

from pipeline.loop.verdict import decide

ALPHA = 0.01            # significance of "something is missing" / "this effect"
ALIASED = 0.9           # aliasing index above which an effect is flagged as mimicked
# |correlation| of two parameters' sizes above which these data cannot tell them
# apart: a change of one is mostly undone by a change of the other
INDISTINCT = 0.95
# a parameter the score leaves out (it adds nothing significant beside the
# first) may still be pinned down: sized when its 95 % interval, +- 2 s.e.,
# spans at most this share of its range
SIZED_SHARE = 0.25
DRAWS = 4000            # null draws of a lack-of-fit test with estimated sigmas
RESOLVED = 20           # below RESOLVED / DRAWS the draws cannot resolve p: F instead


def projector(a):
    """I - A A^+ : removes what a re-calibration of A's columns can fit."""
    n = a.shape[0]
    if a.size == 0:
        return np.eye(n)
    return np.eye(n) - a @ np.linalg.pinv(a)


def tail(ss, dof, nu=math.inf):
    """P(a weighted sum of squares of ``dof`` noise terms >= ss): chi-square
    with known sigmas, F(dof, nu) with sigmas estimated on nu degrees of
    freedom."""
    if math.isinf(nu):
        return float(stats.chi2.sf(ss, dof))
    return float(stats.f.sf(ss / dof, dof, nu))


def log_tail(ss, dof, nu=math.inf):
    if math.isinf(nu):
        return float(stats.chi2.logsf(ss, dof))
    return float(stats.f.logsf(ss / dof, dof, nu))


def simulated_tail(ss, sens, noise, draws=DRAWS):
    """P(SS* >= ss) for the whitened misfit left after fitting the columns
    ``sens`` (unweighted, (n, p)), the sigmas estimated as ``noise`` (a
    pipeline.loop.noise.Sigma) says: the residuals (correlated as its
    covariance is) and the sigmas' estimates drawn together, each draw
    whitened and projected by its own estimates. A fixed seed keeps the
    diagnosis deterministic."""
    rng = np.random.default_rng(0)
    n = len(noise.sigma)
    total, model = noise.draw(rng, draws)
    eps = rng.standard_normal((draws, n))
    sens = sens.reshape(n, -1)
    if noise.correlated:
        # each draw whitened by the Cholesky factor of its own covariance
        rhs = np.concatenate([(eps @ np.linalg.cholesky(noise.covariance()).T)[:, :, None],
                              np.broadcast_to(sens, (draws, n, sens.shape[1]))], axis=2)
        x = np.linalg.solve(np.linalg.cholesky(noise.covariance(total, model)), rhs)
        z, a = x[:, :, 0], x[:, :, 1:]
    else:
        scale = 1.0 / np.sqrt(total)
        z, a = eps * noise.sigma * scale, sens[None, :, :] * scale[:, :, None]
    if sens.size:
        z = z - np.einsum("dnp,dp->dn", a, np.einsum("dpn,dn->dp", np.linalg.pinv(a), z))
    return (1 + int(((z * z).sum(axis=1) >= ss).sum())) / (draws + 1)


def lack_of_fit(y, p_dof, noise=None, sens=None):
    """Test of a weighted residual ``y`` with p_dof fitted columns ``sens``:
    (statistic, degrees of freedom, p-value). With known sigmas (``noise``
    None or of infinite dof) chi-square; with estimated ones by simulation,
    or where the misfit is beyond the simulation's resolution, F."""
    dof = max(len(y) - p_dof, 1)
    ss = float(y @ y)
    if noise is None or math.isinf(noise.dof):
        return ss, dof, tail(ss, dof)
    approx = tail(ss, dof, noise.dof)
    if approx < RESOLVED / DRAWS:
        return ss, dof, approx
    return ss, dof, simulated_tail(ss, sens, noise)


def rank(residual, sigma, cal_sens, candidates, bounds=None, noise=None, alpha=ALPHA):
    """Rank candidate effects by the misfit each explains beyond re-calibration.

    residual, sigma: (n,) model - measured and its combined std;
    cal_sens: (n, p) d model / d calibration knob;
    candidates: {name: (n,) or (n, q) d model / d parameter, one column per
    parameter of the effect (per unit of the parameter)};
    bounds: {name: [(lo, hi), ...]} of each parameter's change allowed from
    the current value, to flag implied sizes the effect cannot reach;
    noise: the pipeline.loop.noise.Sigma the sigmas come from, when they are
    estimated (None: known); alpha: the level of the lack-of-fit decision.
    Returns (verdict dict, rows sorted best first).
    """
    # whitened: W r has unit covariance (with correlated errors W is not diagonal)
    w = noise.whitener() if noise is not None else np.diag(1.0 / np.asarray(sigma, float))
    y = w @ np.asarray(residual, float)
    cal = np.asarray(cal_sens, float).reshape(len(y), -1)
    a = w @ cal
    proj = projector(a)
    py = proj @ y
    p = np.linalg.matrix_rank(a) if a.size else 0
    ss0, dof0, p_lof = lack_of_fit(py, p, noise, cal)
    nu = noise.dof if noise is not None else math.inf
    rows = [_row(name, np.asarray(sens, float).reshape(len(y), -1), w, cal, proj, py,
                 ss0, dof0, p, (bounds or {}).get(name), noise)
            for name, sens in candidates.items()]
    # an effect of q parameters explains more by chance than one of one: the
    # order is by the evidence, the tail of the misfit explained with q dof
    rows.sort(key=lambda r: log_tail(r["score"], r["dof"], nu) if r["score"] > 0 else 0.0)
    verdict = dict(points=len(y), calibration_parameters=int(p), misfit=ss0,
                   dof=dof0, sigma_dof=nu, p_lack_of_fit=p_lof, level=alpha)
    decide(verdict, rows, alpha)
    return verdict, rows


def joint(u, s):
    """The columns of ``u`` (= P s, the weighted signatures ``s`` with
    re-calibration projected out) that these data see, and the covariance of
    their sizes fitted jointly. A column that re-calibration absorbs entirely
    (or that has no signature) has no size these data can give."""
    uu, ss = (u * u).sum(axis=0), (s * s).sum(axis=0)
    seen = np.flatnonzero(uu > 1e-12 * np.maximum(ss, 1e-300))
    return seen, np.linalg.pinv(u[:, seen].T @ u[:, seen])


def errors(cov):
    """Standard errors and correlation matrix of a covariance."""
    se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    return se, cov / np.outer(se, se) if np.all(se > 0) else np.eye(len(se))


def _fit(u, py):
    """Least-squares sizes of the columns ``u`` against ``py``: (sizes, the
    misfit they explain, their covariance)."""
    cov = np.linalg.pinv(u.T @ u)
    g = u.T @ py
    return -cov @ g, float(g @ cov @ g), cov


def _determined(u, py, seen, ss0, dof0):
    """The parameters these data determine: the first one seen (the first
    parameter switches the effect on), then each further one whose addition
    explains a significant part of what is left (partial F at ALPHA). One that
    adds nothing would cost a degree of freedom and hide the effect."""
    used = [int(seen[0])]
    dss = _fit(u[:, used], py)[1]
    for j in seen[1:]:
        more = _fit(u[:, used + [int(j)]], py)[1]
        rest_dof = max(dof0 - len(used) - 1, 1)
        rest = max(ss0 - more, 0.0) / rest_dof
        if rest <= 0 or stats.f.sf((more - dss) / rest, 1, rest_dof) <= ALPHA:
            used.append(int(j))
            dss = more
    return used


def sized(se, lo, hi):
    """Whether a standard error ``se`` pins down a parameter of range lo-hi:
    its 95 % interval spans at most SIZED_SHARE of the range."""
    return bool(np.isfinite(se) and 4.0 * se <= SIZED_SHARE * (hi - lo))


def _row(name, raw, w, cal, proj, py, ss0, dof0, p, bounds, noise):
    """One candidate's statistics from its signature columns ``raw`` (n, q),
    whitened by ``w``, against the projected whitened residual ``py``."""
    nu = noise.dof if noise is not None else math.inf
    s = w @ raw
    q = s.shape[1]
    u = proj @ s
    uu_cols, ss_cols = (u * u).sum(axis=0), (s * s).sum(axis=0)
    seen, cov = joint(u, s)
    row = dict(effect=name, dof=1, score=0.0, p_value=1.0,
               implied_change=[np.nan] * q, implied_se=[np.inf] * q, determined=[False] * q,
               sized=[False] * q,
               correlation=np.eye(q).tolist(), condition_number=np.inf, indistinct=[],
               explained_share=0.0, aliasing=1.0, aliased=True)
    if not len(seen):
        row["verdict"] = "not identifiable from these measurements"
        return row
    # the joint fit of every parameter seen: how well each is pinned down with
    # the others free, and whether two can be told apart
    size = -cov @ (u[:, seen].T @ py)
    se, corr = errors(cov)
    full = np.eye(q)
    full[np.ix_(seen, seen)] = corr
    for k, j in enumerate(seen):
        row["implied_change"][j], row["implied_se"][j] = float(size[k]), float(se[k])
    unit = u[:, seen] / np.sqrt(uu_cols[seen])
    row.update(correlation=full.tolist(), condition_number=float(np.linalg.cond(unit)),
               indistinct=[(int(seen[a]), int(seen[b]), float(corr[a, b]))
                           for a in range(len(seen)) for b in range(a + 1, len(seen))
                           if abs(corr[a, b]) > INDISTINCT])
    # score, p and verdict on the parameters these data determine
    used = _determined(u, py, seen, ss0, dof0)
    size, dss, cov = _fit(u[:, used], py)
    for k, j in enumerate(used):
        row["implied_change"][j] = float(size[k])
        row["implied_se"][j] = float(np.sqrt(max(cov[k, k], 0.0)))
        row["determined"][j] = True
    alias = 1.0 - float(uu_cols[used].sum()) / float(ss_cols[used].sum())
    dof = len(used)
    after = py + u[:, used] @ size
    _, _, p_after = lack_of_fit(after, p + dof, noise, np.column_stack([cal, raw[:, used]]))
    # significant against the noise (chi-square) and against the misfit it
    # leaves unexplained (partial F): any direction takes a small bite out
    # of a large unexplained structure, which is not evidence for it
    rest_dof = max(dof0 - dof, 1)
    rest = max(ss0 - dss, 0.0) / rest_dof
    p_f = float(stats.f.sf(dss / dof / rest, dof, rest_dof)) if rest > 0 else 0.0
    row.update(score=dss, dof=dof, p_value=max(tail(dss, dof, nu), p_f),
               explained_share=dss / ss0 if ss0 > 0 else 0.0, p_lack_of_fit_after=p_after,
               aliasing=alias, aliased=alias > ALIASED)
    reach = bounds or [(-np.inf, np.inf)] * q
    row["sized"] = [sized(se_j, *reach[j]) for j, se_j in enumerate(row["implied_se"])]
    if row["p_value"] > ALPHA:
        row["verdict"] = ("not identifiable from these measurements" if alias > ALIASED
                          else "not supported")
    elif not all(reach[j][0] <= size[k] <= reach[j][1] for k, j in enumerate(used)):
        row["verdict"] = "implied size outside the effect's range"
    elif p_after < ALPHA:
        row["verdict"] = "explains part of the misfit; structure remains"
    else:
        row["verdict"] = "explains the misfit"
    # a strongly aliased effect that the data still demand is named, with a
    # warning: its size leans on the linearised re-calibration, which
    # improve (a real re-run) confirms or refutes
    if row["aliased"] and row["verdict"].startswith("explains"):
        row["verdict"] += "; largely mimicked by re-calibration, confirm with improve"
    return row
