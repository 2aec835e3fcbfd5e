"""Sensitivity analysis and anisotropy curves on any study Dataset.

The properties are taken at the angle x packing level: UCS (peak stress at
confinement 0), Young's modulus (at confinement 0), cohesion and friction angle
(Mohr-Coulomb per angle and packing), and the Brazilian tensile strength of
the discs that split from their centre.
"""
import warnings

import numpy as np
from scipy import stats

PROPERTIES = {
    "ucs": ("peak_stress", "UCS", "MPa"),
    "youngs_modulus": ("youngs_modulus", "Young's modulus", "GPa"),
    "cohesion": ("cohesion", "cohesion", "MPa"),
    "friction_angle": ("friction_angle", "friction angle", "deg"),
    "tensile_strength": ("tensile_strength", "tensile strength", "MPa"),
}


def property_grid(ds, name):
    """(angle, packing) DataArray of one property, or None if the study lacks it."""
    var = PROPERTIES[name][0]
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
    for name, (_, label, units) in PROPERTIES.items():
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


def _band(v):
    """(min, max, mean) over the packings of an (angle, packing) array."""
    with warnings.catch_warnings():      # an angle whose tests all failed is a gap
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmin(v, 1), np.nanmax(v, 1), np.nanmean(v, 1)


def anisotropy_figure(ds, path):
    """Each property versus angle: packing mean, range band and each packing
    (the paper's Figure 7 a-e)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = [n for n in PROPERTIES if property_grid(ds, n) is not None]
    fig, axes = plt.subplots(1, len(names), figsize=(3.2 * len(names), 3.2), squeeze=False)
    for ax, name in zip(axes[0], names):
        _, label, units = PROPERTIES[name]
        da = property_grid(ds, name).transpose("angle", "packing")
        a = ds.angle.values
        v = da.values
        lo, hi, mean = _band(v)
        ax.fill_between(a, lo, hi, color="#9ecae1", alpha=0.6, label="packing range")
        for p in range(v.shape[1]):
            ax.plot(a, v[:, p], ".", color="#3182bd", ms=4)
        ax.plot(a, mean, "-o", color="#08519c", ms=3, label="mean")
        if name == "tensile_strength" and "brazilian_central_cracks" in ds:
            platen = platen_failures(ds).transpose("angle", "packing").values
            if platen.any():
                raw = ds.tensile_strength.transpose("angle", "packing").values
                ax.plot(np.broadcast_to(a[:, None], v.shape)[platen], raw[platen], "o",
                        mfc="none", mec="#de2d26", ms=7, label="broke at a platen\n(left out)")
                ax.legend(fontsize=6)
        ax.set_xlabel("layering angle [deg]")
        ax.set_ylabel(f"{label} [{units}]")
        ax.set_xticks(a)
        ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=7)
    fig.suptitle(ds.attrs.get("title", ""), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path


def anisotropy_comparison_figure(datasets, path):
    """Each property versus angle for several studies on one set of axes:
    packing mean and range of each, e.g. one study at two resolutions.
    ``datasets`` is a list of (label, Dataset)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = [n for n in PROPERTIES
             if any(property_grid(ds, n) is not None for _, ds in datasets)]
    fig, axes = plt.subplots(1, len(names), figsize=(3.2 * len(names), 3.2), squeeze=False)
    for ax, name in zip(axes[0], names):
        _, label, units = PROPERTIES[name]
        for k, (tag, ds) in enumerate(datasets):
            da = property_grid(ds, name)
            if da is None:
                continue
            v = da.transpose("angle", "packing").values
            a = ds.angle.values
            lo, hi, mean = _band(v)
            colour = f"C{k}"
            ax.fill_between(a, lo, hi, color=colour, alpha=0.2)
            ax.plot(a, mean, "-o", color=colour, ms=3, label=tag)
        ax.set_xlabel("layering angle [deg]")
        ax.set_ylabel(f"{label} [{units}]")
        ax.set_xticks(datasets[0][1].angle.values)
        ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=7, title="packing mean and range", title_fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path

