"""Which physical effect is missing? The statistics of the diagnosis.

On the measured points, with residuals r = model - measured and combined
standard deviations sigma (measurement and packing scatter), everything is
weighted by 1/sigma, so a residual at the noise level has size 1:

- the calibration knobs' sensitivities A (d model / d log knob) are projected
  out: what re-calibration could absorb is not evidence of missing physics;
- a lack-of-fit test of what is left against chi-square(n - p) says whether
  anything is missing at this noise level;
- each candidate effect's sensitivity signature s (d model / d parameter,
  measured by switching it on to a trial value) is projected the same way,
  u = P s, and scored by the misfit its best size explains:
  dSS = (u . P y)^2 / (u . u), a chi-square(1) under "not missing", and
  also tested against the misfit it leaves (partial F); its
  implied size with its standard error 1 / |u| (how well these measurements
  pin the effect down with the knobs free), the share of the misfit it
  explains, and an aliasing index
  1 - |u|^2 / |s|^2 (1: re-calibration mimics it entirely) come with it; an
  effect is "not identifiable" when it is strongly aliased and what is left
  of its signature explains nothing significant; a strongly aliased effect
  the data still demand is named with a warning: improve, a real re-run,
  confirms or refutes its size;
- after the best candidate the lack-of-fit test is repeated: if structure
  remains, no candidate explains the data.
"""
import numpy as np
from scipy import stats

ALPHA = 0.01            # significance of "something is missing" / "this effect"
ALIASED = 0.9           # aliasing index above which an effect is flagged as mimicked


def projector(a):
    """I - A A^+ : removes what a re-calibration of A's columns can fit."""
    n = a.shape[0]
    if a.size == 0:
        return np.eye(n)
    return np.eye(n) - a @ np.linalg.pinv(a)


def lack_of_fit(y, p_dof):
    """chi-square test of a weighted residual with p_dof fitted parameters:
    (statistic, degrees of freedom, p-value)."""
    dof = max(len(y) - p_dof, 1)
    ss = float(y @ y)
    return ss, dof, float(stats.chi2.sf(ss, dof))


def rank(residual, sigma, cal_sens, candidates, bounds=None):
    """Rank candidate effects by the misfit each explains beyond re-calibration.

    residual, sigma: (n,) model - measured and its combined std;
    cal_sens: (n, p) d model / d calibration knob;
    candidates: {name: (n,) d model / d parameter (per unit of the parameter)};
    bounds: {name: (lo, hi)} of the parameter change allowed from the current
    value, to flag implied sizes the effect cannot reach.
    Returns (verdict dict, rows sorted best first).
    """
    w = 1.0 / np.asarray(sigma, float)
    y = w * np.asarray(residual, float)
    a = w[:, None] * np.asarray(cal_sens, float).reshape(len(y), -1)
    proj = projector(a)
    py = proj @ y
    p = np.linalg.matrix_rank(a) if a.size else 0
    ss0, dof0, p_lof = lack_of_fit(py, p)
    rows = []
    for name, sens in candidates.items():
        s = w * np.asarray(sens, float)
        u = proj @ s
        uu, ss_s = float(u @ u), float(s @ s)
        alias = 1.0 - uu / ss_s if ss_s > 0 else 1.0
        if uu <= 1e-12 * max(ss_s, 1e-300):
            rows.append(dict(effect=name, score=0.0, p_value=1.0, implied_change=np.nan,
                             implied_se=np.inf, explained_share=0.0, aliasing=alias,
                             verdict="not identifiable from these measurements"))
            continue
        size = -float(u @ py) / uu          # the change that removes the most misfit
        dss = float(u @ py) ** 2 / uu
        after = py + size * u
        _, dof1, p_after = lack_of_fit(after, p + 1)
        # significant against the noise (chi-square) and against the misfit it
        # leaves unexplained (partial F): any direction takes a small bite out
        # of a large unexplained structure, which is not evidence for it
        rest = max(ss0 - dss, 0.0) / max(dof0 - 1, 1)
        p_f = float(stats.f.sf(dss / rest, 1, max(dof0 - 1, 1))) if rest > 0 else 0.0
        row = dict(effect=name, score=dss,
                   p_value=max(float(stats.chi2.sf(dss, 1)), p_f),
                   implied_change=size, implied_se=1.0 / np.sqrt(uu),
                   explained_share=dss / ss0 if ss0 > 0 else 0.0,
                   aliasing=alias, p_lack_of_fit_after=p_after)
        lo, hi = (bounds or {}).get(name, (-np.inf, np.inf))
        if row["p_value"] > ALPHA:
            row["verdict"] = ("not identifiable from these measurements" if alias > ALIASED
                              else "not supported")
        elif not lo <= size <= hi:
            row["verdict"] = "implied size outside the effect's range"
        elif p_after < ALPHA:
            row["verdict"] = "explains part of the misfit; structure remains"
        else:
            row["verdict"] = "explains the misfit"
        # a strongly aliased effect that the data still demand is named, with a
        # warning: its size leans on the linearised re-calibration, which
        # improve (a real re-run) confirms or refutes
        row["aliased"] = alias > ALIASED
        if row["aliased"] and row["verdict"].startswith("explains"):
            row["verdict"] += "; largely mimicked by re-calibration, confirm with improve"
        rows.append(row)
    rows.sort(key=lambda r: -r["score"])
    verdict = dict(points=len(y), calibration_parameters=int(p), misfit=ss0,
                   dof=dof0, p_lack_of_fit=p_lof)
    if p_lof > ALPHA:
        verdict["verdict"] = "nothing is missing at this noise level"
        verdict["effect"] = None
    else:
        best = next((r for r in rows if r["verdict"].startswith("explains the misfit")),
                    None)
        if best is not None:
            verdict["verdict"] = f"missing effect: {best['effect']}"
            verdict["effect"] = best["effect"]
        else:
            verdict["verdict"] = "structure remains that no candidate explains"
            verdict["effect"] = None
    return verdict, rows
