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

The model runs the same packings at every angle and confinement, so its
packing means err together: on the quick quartz schist the packing
deviations of the UCS peak correlate by 0.34 across angles, of E by 0.80 and
of the 4 MPa peak by 0.75. A re-calibration knob absorbs such a common
error, so weighting the points as independent left less misfit than the
sigmas promise (every null p high). The residuals' correlation (``corr``:
the model part's pooled correlation between points of one (test, quantity);
specimens of a lab are independent) makes their covariance, and the tests
whiten with it (``whitener``).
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
    # (pooled relative variance, its dof, (n,) its weight in each point's
    # variance, whether it is the model's)
    parts: tuple
    model_corr: np.ndarray = None    # (n, n) correlation of the model means' errors

    def draw(self, rng, size):
        """(total, model part): (size, n) variances each, as their estimates
        would come out, were the true ones the estimates here."""
        total = np.broadcast_to(self.known, (size, len(self.known))).copy()
        model = np.zeros_like(total)
        for var, dof, weight, of_model in self.parts:
            d = np.outer(rng.chisquare(dof, size) / dof, weight * var)
            total += d
            if of_model:
                model += d
        return total, model

    @property
    def correlated(self):
        return self.model_corr is not None and bool(
            np.any(self.model_corr != np.eye(len(self.sigma))))

    def covariance(self, total=None, model=None):
        """(..., n, n) covariance of the residuals from variances (default:
        the estimates): the model part correlated as ``model_corr`` says."""
        total = self.sigma ** 2 if total is None else total
        model = self.model ** 2 if model is None else model
        corr = np.eye(len(self.sigma)) if self.model_corr is None else self.model_corr
        return covariance(total, model, corr)

    def whitener(self):
        """W with W cov W' = I (the inverse of cov's Cholesky factor)."""
        return np.linalg.inv(np.linalg.cholesky(self.covariance()))


def covariance(total, model, corr):
    """(..., n, n) covariance of residuals whose variances are ``total``, of
    which the model's part ``model`` errs correlated as ``corr`` (n, n) says."""
    n = corr.shape[-1]
    sm = np.sqrt(model)
    cov = sm[..., :, None] * (corr - np.eye(n)) * sm[..., None, :]
    return cov + total[..., :, None] * np.eye(n)


def key_name(key):
    """A noise key (test, quantity) as the diagnosis' JSON names it: the
    packing correlations and the scatter test's rows are looked up by it."""
    return " ".join(key)


def key_correlation(keys, rho):
    """(n, n) correlation of the model's errors between the points named by
    ``keys``: ``rho[key]`` between two points of one key, none across keys."""
    n = len(keys)
    return np.array([[1.0 if i == j else rho.get(keys[i], 0.0) if keys[i] == keys[j] else 0.0
                      for j in range(n)] for i in range(n)])


def effective_dof(dof, keys, counts, rho):
    """{key: dof} of pooled variances whose points share their packings: m
    point variances correlated by rho^2 count as m / (1 + (m - 1) rho^2)
    independent ones."""
    out = {}
    for k, d in dof.items():
        m = sum(1 for kk, c in zip(keys, counts) if kk == k and c > 1)
        out[k] = d / (1 + (m - 1) * rho.get(k, 0.0) ** 2) if m else d
    return out


def packing_correlation(keys, values):
    """{key: pooled correlation of the packing deviations between the points
    of a key}, from ``values`` (n, packings) with packing k the same packing
    at every point (nan where it failed); keys with fewer than two points or
    three packings have none (0). Clipped to [0, 0.95] so that the covariance
    stays well conditioned."""
    values = np.asarray(values, float)
    out = {}
    for key in sorted(set(keys)):
        idx = [i for i, k in enumerate(keys) if k == key]
        num = den = 0.0
        for a in range(len(idx)):
            for b in range(a + 1, len(idx)):
                va, vb = values[idx[a]], values[idx[b]]
                ok = np.isfinite(va) & np.isfinite(vb)
                if ok.sum() < 3:
                    continue
                da, db = va[ok] - va[ok].mean(), vb[ok] - vb[ok].mean()
                num += float(da @ db)
                den += float(np.sqrt((da @ da) * (db @ db)))
        out[key] = float(np.clip(num / den, 0.0, 0.95)) if den > 0 else 0.0
    return out


def pooled(keys, values, stds, counts):
    """Pooled relative variance per key over the points with two or more
    samples: ({key: relative variance}, {key: degrees of freedom})."""
    var, dof = {}, {}
    for key in sorted(set(keys)):
        num = den = 0.0
        for k, v, s, c in zip(keys, values, stds, counts):
            if k == key and c > 1 and math.isfinite(s) and v:
                num += (c - 1) * (s / v) ** 2
                den += c - 1
        if den:
            var[key], dof[key] = num / den, den
    return var, dof


def residual_sigma(keys, model_mean, model_std, packings, measured, measured_std,
                   specimens, scatter, default_rel_std, model_rho=None):
    """A Sigma for the points named by ``keys`` (test, quantity): the model's
    packing mean, std and count at each, the measured value, its file std (nan
    when not given), its number of specimens and their sample std (nan for one);
    ``model_rho``: {key: correlation of the model's packing errors between the
    key's points} (packing_correlation; default none)."""
    n = len(keys)
    model_mean, measured = np.asarray(model_mean, float), np.asarray(measured, float)
    rho = model_rho or {}
    p_var, p_dof = pooled(keys, model_mean, model_std, packings)
    p_dof = effective_dof(p_dof, keys, packings, rho)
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
                 parts=tuple((var[c], dof[c], w, c[0] == "packings")
                             for c, w in weights.items()),
                 model_corr=key_correlation(keys, rho))
