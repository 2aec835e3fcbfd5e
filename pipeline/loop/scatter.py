"""Scatter between specimens against scatter between packings: where an
effect that makes specimens differ (strength scatter) shows, since it hardly
moves the means.

Per (test, quantity) with replicated specimens: the rock's pooled relative
variance between specimens, r (on sum(n - 1) degrees of freedom), against
what the model predicts for it, the pooled relative variance between its
packings m (on sum(N - 1)) plus the specimens' own measurement error e
(the rows' stds, known). Under "the model scatters as the rock does" the
ratio r / (m + e) has its null distribution by simulation, each variance a
chi-square over its dof about the model variance both samples estimate
(pooled); with e > 0 an F on Satterthwaite's dof alarmed at 3 % for a
level of 1 %. The test is two-sided: specimens scattering less than the
model predicts are as much a misfit of its scatter as more. The
quantities' p-values are combined by Fisher's method. Each
candidate effect's trial run gives its packing variance t at the trial
value: an effect whose variance changes explains a difference of
the same sign by the size c with m + (t - m)(c / c_trial)^2 = r - e
(variance changing with the square of the size, as a coefficient of
variation's does).
"""
import math

import numpy as np
from scipy import stats

from pipeline.loop.noise import effective_dof, key_name, pooled
from pipeline.loop.ranking import DRAWS

# a candidate's verdict when it is the missing effect through the scatter alone
EXPLAINS_SCATTER = "explains the scatter between specimens"


def measurement_variance(keys, measured, own_std, specimens):
    """{key: mean (own std / value)^2 over its replicated points}: the part of
    the specimens' scatter that is measurement error (0 where none is given)."""
    out = {}
    for key in sorted(set(keys)):
        vals = [(s / v) ** 2 if s > 0 and v else 0.0
                for k, v, s, n in zip(keys, measured, own_std, specimens) if k == key and n > 1]
        if vals:
            out[key] = float(np.mean(vals))
    return out


def scatter_test(keys, rock, model, own_std, model_rho=None):
    """rock: (values, sample stds, specimens); model: (means, stds, packings)
    per point; model_rho: {key: correlation of the packings' errors between
    its points} (they share packings, so their variances count less).
    Returns a dict: per-quantity ratios and p-values, the combined p (None
    without replicates), and the pooled variances for sizing."""
    r_var, r_dof = pooled(keys, *rock)
    m_var, m_dof = pooled(keys, *model)
    m_dof = effective_dof(m_dof, keys, model[2], model_rho or {})
    e_var = measurement_variance(keys, rock[0], own_std, rock[2])
    per, logs = {}, []
    rng = np.random.default_rng(0)
    for k in sorted(set(r_var) & set(m_var)):
        e = e_var.get(k, 0.0)
        expected = m_var[k] + e
        ratio = r_var[k] / expected if expected > 0 else math.inf
        # under the null both samples estimate the model's variance: pooled
        m0 = max((r_dof[k] * (r_var[k] - e) + m_dof[k] * m_var[k]) / (r_dof[k] + m_dof[k]),
                 0.0)
        r_sim = (m0 + e) * rng.chisquare(r_dof[k], DRAWS) / r_dof[k]
        m_sim = m0 * rng.chisquare(m_dof[k], DRAWS) / m_dof[k]
        sim = r_sim / np.maximum(m_sim + e, 1e-300)
        above = (1 + int((sim >= ratio).sum())) / (DRAWS + 1)
        below = (1 + int((sim <= ratio).sum())) / (DRAWS + 1)
        p = min(1.0, 2 * min(above, below))
        per[key_name(k)] = dict(specimen_rel_var=r_var[k], packing_rel_var=m_var[k],
                                measurement_rel_var=e, ratio=ratio, p_value=p,
                                direction="more" if above < below else "less",
                                dof=(r_dof[k], m_dof[k]))
        logs.append(math.log(max(p, 1e-300)))
    p_all = float(stats.chi2.sf(-2 * sum(logs), 2 * len(logs))) if logs else None
    return dict(per_quantity=per, p_value=p_all, keys=sorted(set(r_var) & set(m_var)),
                rock=r_var, rock_dof=r_dof, model=m_var, measurement=e_var)


def implied_size(test, keys, trial, trial_change, reference=None):
    """(size change, its standard error) of an effect whose trial (means,
    stds, packings) at ``trial_change`` from its off-value changes the packing
    variance, from the rock's difference from the model's; (nan, inf) when
    it changes none. ``reference``: the model's (means, stds, packings) on
    the packings the trial ran on, where they are not the test's model's."""
    t_var, _ = pooled(keys, *trial)
    ref = test["model"] if reference is None else pooled(keys, *reference)[0]
    num = den = var = 0.0
    for k in test["keys"]:
        if k not in t_var or k not in ref or t_var[k] == ref[k]:
            continue
        gain = t_var[k] - ref[k]
        excess = test["rock"][k] - test["measurement"].get(k, 0.0) - test["model"][k]
        w = test["rock_dof"][k]
        num += w * excess * gain
        den += w * gain * gain
        var += w * w * gain * gain * 2 * test["rock"][k] ** 2 / test["rock_dof"][k]
    if den == 0:
        return math.nan, math.inf
    ratio = num / den                 # (c / c_trial)^2
    ratio_se = math.sqrt(var) / den
    c = abs(trial_change) * math.sqrt(max(ratio, 0.0))
    # d c / d ratio = c_trial / (2 sqrt(ratio)); near zero the size is unresolved
    se = abs(trial_change) * ratio_se / (2 * math.sqrt(ratio)) if ratio > 0 else math.inf
    return math.copysign(c, trial_change), se


def with_scatter(verdict, ranking, test, sizes, bounds, alpha):
    """The verdict and ranking with the scatter test beside the lack of fit
    of the means, one rule for both: each at alpha / 2 (so the two together
    alarm at alpha), the means first. When only the scatter between specimens
    misfits, the candidate whose trial explains it most significantly
    (its implied size within its range) is the missing effect. ``sizes``:
    {effect: (change, se)}; ``bounds``: {effect: (lo, hi)} of the change."""
    verdict = dict(verdict, p_scatter=test["p_value"])
    for r in ranking:
        change, se = sizes.get(r["effect"], (math.nan, math.inf))
        r["scatter_change"], r["scatter_se"] = change, se
    if (test["p_value"] is None or test["p_value"] > alpha / 2
            or not verdict["verdict"].startswith("nothing is missing")):
        return verdict, ranking
    # a size of 0 +- inf (a trial that moves the scatter the other way) explains nothing
    fits = [n for n, (c, se) in sizes.items()
            if c != 0 and math.isfinite(c) and 0 < se < math.inf
            and bounds[n][0] <= c <= bounds[n][1]]
    # the scatter decides now, whichever candidate led on the means
    verdict.pop("leading", None)
    verdict.pop("leading_p", None)
    if not fits:
        verdict.update(verdict="structure remains that no candidate explains", effect=None)
        return verdict, ranking
    best = max(fits, key=lambda n: abs(sizes[n][0]) / sizes[n][1])
    verdict.update(verdict=f"missing effect: {best}", effect=best)
    row = next(r for r in ranking if r["effect"] == best)
    row["verdict"] = EXPLAINS_SCATTER
    return verdict, [row] + [r for r in ranking if r is not row]
