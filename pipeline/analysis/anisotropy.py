"""Sensitivity analysis and anisotropy curves on any study Dataset.

The properties are taken at the angle x packing level: UCS (peak stress at
confinement 0), Young's modulus (at confinement 0), cohesion and friction angle
(Mohr-Coulomb per angle and packing), and the Brazilian tensile strength of
the discs that split from their centre.
"""
import numpy as np
from scipy import stats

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
    effects against the residual. Each effect's sum of squares is what the
    additive model loses without it (type II), so with missing cells the three
    shares need not add up to one; with none they are the classical ones."""
    y = np.asarray(values, float)
    rows, cols = np.nonzero(np.isfinite(y))
    obs = y[rows, cols]
    a_levels, a_index = np.unique(rows, return_inverse=True)
    p_levels, p_index = np.unique(cols, return_inverse=True)
    angle = np.eye(len(a_levels))[a_index][:, 1:]
    packing = np.eye(len(p_levels))[p_index][:, 1:]
    ones = np.ones((len(obs), 1))
    rss_full, df_full = _residual(np.hstack([ones, angle, packing]), obs)
    rss_no_angle, _ = _residual(np.hstack([ones, packing]), obs)
    rss_no_packing, _ = _residual(np.hstack([ones, angle]), obs)
    ss_t = float(np.sum((obs - obs.mean()) ** 2))
    ss_a = max(rss_no_angle - rss_full, 0.0)
    ss_p = max(rss_no_packing - rss_full, 0.0)
    ss_r = max(rss_full, 0.0)
    df_a, df_p, df_r = angle.shape[1], packing.shape[1], df_full
    out = dict(angle_share=ss_a / ss_t if ss_t > 0 else 0.0,
               packing_share=ss_p / ss_t if ss_t > 0 else 0.0,
               residual_share=ss_r / ss_t if ss_t > 0 else 0.0,
               p_angle=np.nan, p_packing=np.nan)
    # an exact fit (zero residual up to rounding) leaves nothing to test against
    if df_r > 0 and ss_r > 1e-12 * ss_t:
        ms_r = ss_r / df_r
        out["p_angle"] = float(stats.f.sf(ss_a / df_a / ms_r, df_a, df_r)) if df_a else np.nan
        out["p_packing"] = float(stats.f.sf(ss_p / df_p / ms_r, df_p, df_r)) if df_p else np.nan
    return out


def _residual(design, y):
    """(residual sum of squares, residual degrees of freedom) of a least-squares fit."""
    coef, _, rank, _ = np.linalg.lstsq(design, y, rcond=None)
    return float(np.sum((y - design @ coef) ** 2)), len(y) - int(rank)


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
