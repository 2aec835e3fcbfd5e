"""Anisotropy figures: each property versus layering angle with its packing
spread (the seed paper's Figure 7), for one study or several side by side."""
import warnings

import numpy as np

from pipeline.analysis.anisotropy import platen_failures, property_grid
from pipeline.spec.quantities import PROPERTIES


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
        label, units = PROPERTIES[name].label, PROPERTIES[name].units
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
