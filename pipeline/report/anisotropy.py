"""Anisotropy figures: each property versus layering angle with its packing
spread (the seed paper's Figure 7), for one study or several side by side."""
import warnings

import numpy as np

from pipeline.analysis.anisotropy import platen_failures, property_grid
from pipeline.report.canvas import new_figure
from pipeline.run.dataset import brazilian_peaks
from pipeline.spec.quantities import PROPERTIES


def _band(v):
    """(min, max, mean) over the packings of an (angle, packing) array."""
    with warnings.catch_warnings():      # an angle whose tests all failed is a gap
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmin(v, 1), np.nanmax(v, 1), np.nanmean(v, 1)


def _lab_points(ax, measurements, name):
    """The measured values of property ``name`` with their std as error bars."""
    prop = PROPERTIES[name]
    rows = [m for m in measurements or () if m.test == prop.test and m.quantity == prop.quantity]
    if rows:
        ax.errorbar([m.angle_deg for m in rows], [m.value for m in rows],
                    yerr=[0.0 if np.isnan(m.std) else m.std for m in rows], fmt="D",
                    color="#d95f0e", ms=4, capsize=2, zorder=5, label="measured")


def _axes(fig, n):
    return fig.subplots(1, n, squeeze=False)[0]


def _finish(fig, axes, title):
    """One legend for the figure, below the panels (inside, it hid data), and
    the title."""
    handles = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=len(handles),
               fontsize=7, frameon=False)
    return fig


def anisotropy_figure(ds, measurements=None):
    """Each property versus angle: packing mean, range band and each packing
    (the paper's Figure 7 a-e), with ``measurements`` (lab rows) over them."""
    names = [n for n in PROPERTIES if property_grid(ds, n) is not None]
    fig = new_figure(figsize=(3.2 * len(names), 3.6))
    axes = _axes(fig, len(names))
    for ax, name in zip(axes, names):
        label, units = PROPERTIES[name].label, PROPERTIES[name].units
        da = property_grid(ds, name).transpose("angle", "packing")
        a = ds.angle.values
        v = da.values
        lo, hi, mean = _band(v)
        ax.fill_between(a, lo, hi, color="#9ecae1", alpha=0.6, label="packing range")
        for p in range(v.shape[1]):
            ax.plot(a, v[:, p], ".", color="#3182bd", ms=4,
                    label="one packing" if p == 0 else None)
        ax.plot(a, mean, "-o", color="#08519c", ms=3, label="packing mean")
        if name == "tensile_strength" and "brazilian_central_cracks" in ds:
            platen = platen_failures(ds).transpose("angle", "packing").values
            if platen.any():
                raw = brazilian_peaks(ds).transpose("angle", "packing").values
                ax.plot(np.broadcast_to(a[:, None], v.shape)[platen], raw[platen], "o",
                        mfc="none", mec="#de2d26", ms=7, label="broke at a platen (left out)")
        _lab_points(ax, measurements, name)
        ax.set_xlabel("layering angle [deg]")
        ax.set_ylabel(f"{label} [{units}]")
        ax.set_xticks(a)
        ax.tick_params(labelsize=7)
    return _finish(fig, axes, ds.attrs.get("title", ""))


def anisotropy_comparison_figure(datasets, measurements=None):
    """Each property versus angle for several studies on one set of axes:
    packing mean and range of each, e.g. one study at two resolutions, with
    ``measurements`` (lab rows) over them. ``datasets`` is a list of (label,
    Dataset)."""
    names = [n for n in PROPERTIES
             if any(property_grid(ds, n) is not None for _, ds in datasets)]
    fig = new_figure(figsize=(3.2 * len(names), 3.6))
    axes = _axes(fig, len(names))
    for ax, name in zip(axes, names):
        label, units = PROPERTIES[name].label, PROPERTIES[name].units
        for k, (tag, ds) in enumerate(datasets):
            da = property_grid(ds, name)
            if da is None:
                continue
            v = da.transpose("angle", "packing").values
            a = ds.angle.values
            lo, hi, mean = _band(v)
            colour = f"C{k}"
            ax.fill_between(a, lo, hi, color=colour, alpha=0.2)
            ax.plot(a, mean, "-o", color=colour, ms=3, label=f"{tag} (packing mean, range)")
        _lab_points(ax, measurements, name)
        ax.set_xlabel("layering angle [deg]")
        ax.set_ylabel(f"{label} [{units}]")
        ax.set_xticks(datasets[0][1].angle.values)
        ax.tick_params(labelsize=7)
    return _finish(fig, axes, "anisotropy compared: " + ", ".join(t for t, _ in datasets))
