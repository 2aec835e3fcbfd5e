"""Figures and tables a study writes beside its netCDF: anisotropy curves and
table, stress-strain curves per angle, and UCS failure modes per angle."""
import csv
from pathlib import Path
from types import SimpleNamespace

import matplotlib
import numpy as np

from pipeline.analysis.anisotropy import anisotropy_table
from pipeline.report.anisotropy import anisotropy_figure
from pipeline.report.canvas import new_figure, save
from pipeline.report.figures import draw_failure, scale_bar, specimen_bounds

TABLE_COLUMNS = ("rank", "property", "units", "min", "angle_of_min", "max", "angle_of_max",
                 "anisotropy_ratio", "relative_range", "packing_spread", "angle_share",
                 "packing_share", "residual_share", "p_angle", "p_packing", "tests_used", "tests")


def write_table(rows, path):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=TABLE_COLUMNS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    return path


def _resolution(ds):
    return f"{ds.attrs['resolution']} resolution" if "resolution" in ds.attrs else ""


def stress_strain_figure(ds, packing=0):
    """Axial stress-strain curves per angle, one panel per confinement."""
    confs = ds.confinement.values
    fig = new_figure(figsize=(3.3 * len(confs), 3.4))
    axes = fig.subplots(1, len(confs), squeeze=False, sharey=True)
    colours = matplotlib.colormaps["viridis"](np.linspace(0, 0.9, len(ds.angle)))
    for ax, c in zip(axes[0], confs):
        for colour, a in zip(colours, ds.angle.values):
            e = ds.curve_axial_strain.sel(angle=a, confinement=c, packing=packing).values
            s = ds.curve_axial_stress.sel(angle=a, confinement=c, packing=packing).values
            ax.plot(1e3 * e, s, color=colour, lw=1, label=f"{a:g}\u00b0")
        ax.set_title("UCS" if c == 0 else f"\u03c3\u2083 = {c:g} MPa", fontsize=9)
        ax.set_xlabel("axial strain [10$^{-3}$]")
    axes[0][0].set_ylabel("axial stress [MPa]")
    # below the curves' post-peak ends: the one corner no curve crosses
    axes[0][-1].legend(fontsize=6, title="layering", title_fontsize=7, loc="lower right")
    fig.suptitle(f"{ds.attrs.get('title', 'study')}: stress-strain curves, packing {packing}",
                 fontsize=8)
    fig.tight_layout()
    return fig


def failure_picture(ds, angle):
    """The UCS failure state at ``angle`` from a study Dataset (packing 0), in
    the form ``draw_failure`` takes, or None if that test did not finish."""
    if "failure_disc_r" not in ds:
        return None
    sel = {k: ds[f"failure_disc_{k}"].sel(angle=angle).values for k in ("x", "y", "r",
                                                                          "mineral")}
    keep = np.isfinite(sel["r"])
    if not keep.any():
        return None
    cr = {k: ds[f"failure_crack_{k}"].sel(angle=angle).values
          for k in ("x", "y", "length", "orientation", "mode")}
    real = np.isfinite(cr["mode"])
    cracks = {k: v[real] for k, v in cr.items()}
    cracks["mode"] = cracks["mode"].astype(int)
    return SimpleNamespace(
        test="ucs", angle_deg=float(angle), cracks=cracks,
        final=dict(pos=np.column_stack([sel["x"][keep], sel["y"][keep]]),
                   rad=sel["r"][keep], label=sel["mineral"][keep].astype(int)))


def failure_modes_figure(ds):
    """UCS failure picture at each angle (the paper's Figure 6), or None."""
    items = [(a, failure_picture(ds, a)) for a in ds.angle.values]
    items = [(a, r) for a, r in items if r is not None]
    if not items:
        return None
    fig = new_figure(figsize=(2.1 * len(items), 4.3))
    axes = fig.subplots(1, len(items), squeeze=False)
    # one bar length for all panels, so that they compare at a glance
    width = min(_width_mm(res) for _, res in items)
    for ax, (angle, res) in zip(axes[0], items):
        draw_failure(ax, res, title=f"{angle:g}\u00b0")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_xlabel("")
        ax.set_ylabel("")
        scale_bar(ax, width)
    fig.suptitle(f"UCS failure modes, packing 0, {_resolution(ds)}: red tensile, blue shear "
                 "cracks; tan mica, pale quartz", fontsize=8)
    fig.tight_layout()
    return fig


def _width_mm(res):
    lo, hi = specimen_bounds(res.final["pos"] * 1e3, res.final["rad"] * 1e3)
    return hi[0] - lo[0]


def write_study_report(ds, folder, measurements=None):
    """All figures and the anisotropy table; returns their paths.
    ``measurements`` (lab rows, e.g. the calibration data) are drawn over the
    anisotropy curves."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = {}
    rows = anisotropy_table(ds)
    if rows:
        out["anisotropy_table"] = str(write_table(rows, folder / "anisotropy.csv"))
        out["anisotropy_figure"] = str(save(anisotropy_figure(ds, measurements),
                                            folder / "anisotropy.png"))
    if "curve_axial_stress" in ds and np.isfinite(ds.curve_axial_stress.values).any():
        out["stress_strain_figure"] = str(save(stress_strain_figure(ds),
                                               folder / "stress_strain.png"))
    picture = failure_modes_figure(ds)
    if picture is not None:
        out["failure_modes_figure"] = str(save(picture, folder / "failure_modes.png"))
    return out
