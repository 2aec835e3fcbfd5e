"""How uncertain a residual (model mean - measured mean) is, counted once.

A residual compares two means, each uncertain by its own sampling:

- the model's mean over N packings: packing scatter s_p over sqrt(N);
- the measured value: the standard error of the replicate specimens' mean,
  specimen scatter s_r over sqrt(n), or the file's std for a single
  specimen (where the file gives none: the pooled specimen scatter of its
  kind, or else 5 % of the value).

A scatter from two or three samples at one point is itself too uncertain to
weigh a residual with (one point's could be nearly zero), so each is pooled
over the points that share a (test, quantity): the relative variance,
weighted by its degrees of freedom, sum(N - 1) or sum(n - 1). With estimated
sigmas a weighted sum of squares is no longer chi-square-distributed, and
those degrees of freedom carry on into the tests: ``dof`` is that of the
combined estimate (Satterthwaite's rule over the average share each pooled
estimate has of the points' variances), for F tests; ``draw`` samples the
estimates as they scatter (each pooled variance as chi-square over its dof),
so that a test can take its null distribution by simulation, which one F only
approximates when several pooled estimates weigh different points. Stds the
file gives for single specimens, and the default, count as known.
"""
from dataclasses import dataclass
import math

import numpy as np


@dataclass(frozen=True)
class Sigma:
    sigma: np.ndarray           # (n,) std of each residual
    model: np.ndarray           # (n,) std of the model's packing mean
    measured: np.ndarray        # (n,) std of the measured value
    packing_scatter: np.ndarray  # (n,) pooled std between packings (one packing)
    dof: float                  # of the sigmas' estimate; inf when all are known
    known: np.ndarray           # (n,) the part of each variance known exactly
    # (pooled relative variance, its dof, (n,) its weight in each point's variance)
    parts: tuple

    def draw(self, rng, size):
        """(size, n) variances as their estimates would come out, were the
        true ones the estimates here."""
        out = np.broadcast_to(self.known, (size, len(self.known))).copy()
        for var, dof, weight in self.parts:
            out += np.outer(rng.chisquare(dof, size) / dof, weight * var)
        return out


def pooled(keys, values, stds, counts):
    """Pooled relative variance per key over the points with two or more
    samples: ({key: relative variance}, {key: degrees of freedom})."""
    var, dof = {}, {}
    for key in set(keys):
        num = den = 0.0
        for k, v, s, c in zip(keys, values, stds, counts):
            if k == key and c > 1 and math.isfinite(s) and v:
                num += (c - 1) * (s / v) ** 2
                den += c - 1
        if den:
            var[key], dof[key] = num / den, den
    return var, dof


def residual_sigma(keys, model_mean, model_std, packings, measured, measured_std,
                   specimens, scatter, default_rel_std):
    """A Sigma for the points named by ``keys`` (test, quantity): the model's
    packing mean, std and count at each, the measured value, its file std (nan
    when not given), its number of specimens and their sample std (nan for one)."""
    n = len(keys)
    model_mean, measured = np.asarray(model_mean, float), np.asarray(measured, float)
    p_var, p_dof = pooled(keys, model_mean, model_std, packings)
    r_var, r_dof = pooled(keys, measured, scatter, specimens)
    known = np.zeros(n)
    # the weight of each pooled estimate in each point's variance
    weights = {("packings", k): np.zeros(n) for k in p_var}
    weights.update({("specimens", k): np.zeros(n) for k in r_var})
    for i, k in enumerate(keys):
        if k in p_var:
            weights[("packings", k)][i] = model_mean[i] ** 2 / max(packings[i], 1)
        # a single specimen whose file gives no std is as uncertain as the
        # replicated specimens of its kind, where there are any
        if k in r_var and (specimens[i] > 1 or not measured_std[i] > 0):
            weights[("specimens", k)][i] = measured[i] ** 2 / specimens[i]
        else:
            s = measured_std[i]
            known[i] = (s if s > 0 else default_rel_std * abs(measured[i])) ** 2
    var = {("packings", k): v for k, v in p_var.items()}
    var.update({("specimens", k): v for k, v in r_var.items()})
    dof = {("packings", k): d for k, d in p_dof.items()}
    dof.update({("specimens", k): d for k, d in r_dof.items()})
    var_model = sum((var[c] * w for c, w in weights.items() if c[0] == "packings"),
                    np.zeros(n))
    total = known + sum((var[c] * w for c, w in weights.items()), np.zeros(n))
    safe = np.where(total > 0, total, 1.0)
    inv = sum(float(np.mean(var[c] * w / safe)) ** 2 / dof[c] for c, w in weights.items())
    return Sigma(sigma=np.sqrt(total), model=np.sqrt(var_model),
                 measured=np.sqrt(total - var_model),
                 packing_scatter=np.sqrt([p_var.get(k, 0.0) for k in keys]) * np.abs(model_mean),
                 dof=1.0 / inv if inv > 0 else math.inf, known=known,
                 parts=tuple((var[c], dof[c], w) for c, w in weights.items()))
