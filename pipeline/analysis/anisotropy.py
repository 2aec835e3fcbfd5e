"""Sensitivity analysis and anisotropy curves on any study Dataset.

The properties are taken at the angle x packing level: UCS (peak stress at
confinement 0), Young's modulus (at confinement 0), cohesion and friction angle
(Mohr-Coulomb per angle and packing), and the Brazilian tensile strength of
the discs that split from their centre.
"""
import numpy as np

from pipeline.spec.quantities import PROPERTIES


def property_grid(ds, name):
    """(angle, packing) DataArray of one property, or None if the study lacks it."""
    var = PROPERTIES[name].quantity
    if var not in ds:
        return None
    da = ds[var]
    if "confinement" in da.dims:
        if 0.0 not in ds.confinement.values:
            return None
        da = da.sel(confinement=0.0)
    if name == "tensile_strength" and "brazilian_central_cracks" in ds:
        da = da.where(~platen_failures(ds))
    return da if np.isfinite(da.values).any() else None


def platen_failures(ds):
    """(angle, packing) mask of Brazilian discs that peaked with no crack near
    their centre. The ISRM method rejects such a test: the disc broke at a
    loading point, so its peak is a contact strength, not the tensile strength."""
    return ds.brazilian_central_cracks == 0


def variance_decomposition(values):
    """Two-way decomposition of an (angle, packing) table without replication,
    NaN for a missing cell: shares of the total sum of squares due to angle,
    packing and residual, and the F-test p-values of the angle and packing
    effects against the residual. It is the type II analysis of variance of
    the additive model value ~ angle + packing (statsmodels' ``anova_lm``):
    each effect's sum of squares is what the model loses without it, so with
    missing cells the three shares need not add up to one; with none they are
    the classical ones."""
    # statsmodels takes seconds to import; only this table needs it
    import pandas as pd
    import statsmodels.formula.api as smf
    from statsmodels.stats.anova import anova_lm
    y = np.asarray(values, float)
    rows, cols = np.nonzero(np.isfinite(y))
    cells = pd.DataFrame(dict(value=y[rows, cols], angle=rows, packing=cols))
    full = smf.ols("value ~ C(angle) + C(packing)", cells).fit()
    if full.df_resid > 0:
        table = anova_lm(full, typ=2)
        ss_a, ss_p, ss_r = (max(float(v), 0.0) for v in table["sum_sq"])
    else:
        # as many cells as the additive model has parameters (missing cells on
        # a sparse grid): it fits exactly, and each effect's sum of squares is
        # what the model without it leaves; anova_lm has no residual to test
        ss_r = 0.0
        ss_a = float(smf.ols("value ~ C(packing)", cells).fit().ssr)
        ss_p = float(smf.ols("value ~ C(angle)", cells).fit().ssr)
    ss_t = float(np.sum((cells.value - cells.value.mean()) ** 2))
    out = dict(angle_share=ss_a / ss_t if ss_t > 0 else 0.0,
               packing_share=ss_p / ss_t if ss_t > 0 else 0.0,
               residual_share=ss_r / ss_t if ss_t > 0 else 0.0,
               p_angle=np.nan, p_packing=np.nan)
    # an exact fit (zero residual up to rounding) leaves nothing to test against
    if full.df_resid > 0 and ss_r > 1e-12 * ss_t:
        out["p_angle"], out["p_packing"] = (float(p) for p in table["PR(>F)"].iloc[:2])
    return out


def anisotropy_table(ds):
    """One row per property: extremes of the packing mean over angle, the
    anisotropy ratio max/min, the relative range, and the variance shares.
    Rows are ranked by the share of variance due to angle (most sensitive first)."""
    rows = []
    for name, prop in PROPERTIES.items():
        label, units = prop.label, prop.units
        da = property_grid(ds, name)
        if da is None:
            continue
        full = da.transpose("angle", "packing").values
        measured = np.isfinite(full).any(axis=1)     # angles with a finished test
        table = full[measured]
        angles = ds.angle.values[measured]
        mean = np.nanmean(table, axis=1)
        k_min, k_max = int(np.nanargmin(mean)), int(np.nanargmax(mean))
        row = dict(property=name, label=label, units=units,
                   min=float(mean[k_min]), angle_of_min=float(angles[k_min]),
                   max=float(mean[k_max]), angle_of_max=float(angles[k_max]),
                   anisotropy_ratio=float(mean[k_max] / mean[k_min]),
                   relative_range=float((mean[k_max] - mean[k_min]) / np.nanmean(mean)),
                   packing_spread=float(np.nanmean(np.nanmax(table, 1) - np.nanmin(table, 1))),
                   tests_used=int(np.isfinite(table).sum()), tests=int(full.size))
        if len(angles) >= 2 and np.isfinite(table).any(axis=0).sum() >= 2:
            row.update(variance_decomposition(table))
        rows.append(row)
    rows.sort(key=lambda r: -r.get("angle_share", r["relative_range"]))
    for k, r in enumerate(rows, 1):
        r["rank"] = k
    return rows
