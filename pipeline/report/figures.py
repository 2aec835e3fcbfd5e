"""Pictures of virtual tests: failure mode (the paper's Figure 6) and
stress-strain curves. Functions return a Figure; ``canvas.save`` writes it."""
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.lines import Line2D
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar
import numpy as np

from pipeline.report.canvas import new_figure

MINERAL_COLOURS = ("#c9b38f", "#e8eef5")     # mica (tan), quartz (pale)
CRACK_COLOURS = {1: "#d62728", 2: "#1f4fbf"}  # tension red, shear blue
TEST_TITLES = {"ucs": "UCS", "triaxial": "biaxial", "brazilian": "Brazilian"}


def draw_failure(ax, result, title=None):
    """Discs coloured by mineral, cracks as segments coloured by type, in mm."""
    pos = result.final["pos"] * 1e3
    rad = result.final["rad"] * 1e3
    colours = np.array(MINERAL_COLOURS)[result.final["label"]]
    ax.add_collection(EllipseCollection(2 * rad, 2 * rad, np.zeros_like(rad), units="xy",
                                        offsets=pos, offset_transform=ax.transData,
                                        facecolors=colours, edgecolors="#8a8a8a",
                                        linewidths=0.15))
    c = result.cracks
    if len(c["mode"]):
        half = 0.5 * c["length"] * 1e3
        d = np.column_stack([np.cos(c["orientation"]), np.sin(c["orientation"])]) * half[:, None]
        mid = np.column_stack([c["x"], c["y"]]) * 1e3
        segs = np.stack([mid - d, mid + d], axis=1)
        ax.add_collection(LineCollection(segs, colors=[CRACK_COLOURS[m] for m in c["mode"]],
                                         linewidths=1.0))
    lo, hi = specimen_bounds(pos, rad)
    pad = 0.04 * (hi - lo).max()
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    n_t = int(np.sum(c["mode"] == 1))
    n_s = int(np.sum(c["mode"] == 2))
    ax.set_title(title or f"{TEST_TITLES[result.test]} {result.angle_deg:g}\u00b0: "
                 f"{n_t} tensile, {n_s} shear cracks", fontsize=9)
    return ax


def specimen_bounds(pos, rad):
    """(lo, hi) corners of the specimen in the units of ``pos``: the extent of
    its bulk (0.5-99.5 % of the disc centres, widened by 5 % and a radius), so
    that a few discs ejected at failure do not shrink the picture."""
    lo, hi = np.percentile(pos, 0.5, axis=0), np.percentile(pos, 99.5, axis=0)
    pad = 0.05 * (hi - lo) + rad.max()
    full_lo = (pos - rad[:, None]).min(axis=0)
    full_hi = (pos + rad[:, None]).max(axis=0)
    return np.maximum(full_lo, lo - pad), np.minimum(full_hi, hi + pad)


def scale_bar(ax, width_mm):
    """A bar of a round length, about a third of ``width_mm``, in the corner."""
    length = next(v for v in (50, 20, 10, 5, 2, 1, 0.5) if v <= width_mm / 3)
    ax.add_artist(AnchoredSizeBar(ax.transData, length, f"{length:g} mm", "lower left",
                                  pad=0.3, borderpad=0.2, sep=2, frameon=False,
                                  size_vertical=0.01 * width_mm, fontproperties=dict(size=6)))


def _legend(ax):
    handles = [Line2D([], [], color=CRACK_COLOURS[1], label="tensile crack"),
               Line2D([], [], color=CRACK_COLOURS[2], label="shear crack"),
               Line2D([], [], marker="o", ls="", mfc=MINERAL_COLOURS[0], mec="#8a8a8a",
                      label="mica"),
               Line2D([], [], marker="o", ls="", mfc=MINERAL_COLOURS[1], mec="#8a8a8a",
                      label="quartz")]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2,
              fontsize=7, frameon=False)


def draw_stress_strain(ax, result):
    """Axial (and lateral) stress-strain with the crack count on a twin axis."""
    h = result.history
    k = int(np.argmax(h["axial_stress"]))
    ax.plot(h["axial_strain"] * 1e3, h["axial_stress"] / 1e6, color="k", label="axial")
    if result.test != "brazilian":
        ax.plot(h["lateral_strain"] * 1e3, h["axial_stress"] / 1e6, color="0.5", ls="--",
                label="lateral")
    ax.plot(h["axial_strain"][k] * 1e3, h["axial_stress"][k] / 1e6, "o", color="#d62728",
            label=f"peak {h['axial_stress'][k] / 1e6:.1f} MPa")
    ax.set_xlabel("strain [10$^{-3}$] (compression +)")
    ax.set_ylabel("stress [MPa]" if result.test != "brazilian"
                  else "2F / (\u03c0 D t) [MPa]")
    twin = ax.twinx()
    twin.plot(h["axial_strain"] * 1e3, h["cracks"], color="#1f4fbf", lw=0.8)
    twin.set_ylabel("cracks", color="#1f4fbf")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(f"{TEST_TITLES[result.test]} {result.angle_deg:g}\u00b0"
                 + (f", \u03c3\u2083 = {result.confinement / 1e6:g} MPa"
                    if result.confinement else ""), fontsize=9)


def test_figure(result, subtitle=""):
    """Failure mode beside the stress-strain curve of one virtual test."""
    ratio = 1.0 if result.test == "brazilian" else 2.0
    fig = new_figure(figsize=(9, 4.6 * max(1.0, ratio / 1.6)))
    a, b = fig.subplots(1, 2, gridspec_kw=dict(width_ratios=[1, 1.3]))
    draw_failure(a, result)
    _legend(a)
    draw_stress_strain(b, result)
    if subtitle:
        fig.suptitle(subtitle, fontsize=8)
    fig.tight_layout()
    return fig
