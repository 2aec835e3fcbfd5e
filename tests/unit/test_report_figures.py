"""The report's figures: no backend chosen at import, maps that compare on one
colour scale, readable labels, and failure pictures framed on the specimen."""
import math
import subprocess
import sys

import numpy as np

from pipeline.report.diagnosis import error_limit, where_it_fails_figure
from pipeline.report.figures import specimen_bounds


def _rows(scale):
    rows = [dict(test="ucs" if c == 0 else "triaxial", angle_deg=a, confinement_mpa=c,
                 quantity="peak_stress", units="MPa", rel_error=scale * (a - 45) / 45, z=0.0,
                 fails=False) for a in (0, 45, 90) for c in (0.0, 4.0)]
    rows += [dict(test="brazilian", angle_deg=a, confinement_mpa=math.nan,
                  quantity="tensile_strength", units="MPa", rel_error=scale, z=3.0, fails=True)
             for a in (0, 90)]
    return rows


def test_importing_the_report_leaves_the_backend_alone():
    code = ("import matplotlib\n"
            "import pipeline.report.study, pipeline.report.diagnosis, pipeline.report.figures\n"
            "import pipeline.cli, pipeline.workflow.study\n"
            "print(matplotlib.rcParams['backend'])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={"MPLBACKEND": "svg", "PATH": ""}, check=True)
    assert out.stdout.strip() == "svg"


def test_before_and_after_maps_share_one_colour_scale():
    before, after = _rows(0.7), _rows(0.05)
    lim = error_limit(before, after)
    assert lim == 0.7
    scales = [tuple(ax.images[0].get_clim()) for rows in (before, after)
              for ax in where_it_fails_figure(rows, limit=lim).axes if ax.images]
    assert set(scales) == {(-70.0, 70.0)}


def test_maps_have_square_cells_and_plain_titles():
    fig = where_it_fails_figure(_rows(0.2))
    maps = [ax for ax in fig.axes if ax.images]
    assert [ax.get_title() for ax in maps] == ["UCS / triaxial peak stress [MPa]",
                                               "Brazilian tensile strength [MPa]"]
    assert all(ax.get_aspect() == 1.0 for ax in maps)
    assert list(maps[1].get_yticks()) == []       # one row: no confinement axis


def test_an_ejected_disc_does_not_widen_the_failure_picture():
    rng = np.random.default_rng(0)
    pos = np.column_stack([rng.uniform(0, 50, 2000), rng.uniform(0, 100, 2000)])
    rad = np.full(2000, 0.5)
    pos[0] = (400.0, -300.0)                       # thrown far off at failure
    lo, hi = specimen_bounds(pos, rad)
    # the whole specimen in view, at most a tenth wider than it (plus a radius a side)
    assert lo[0] < 0.0 and hi[0] > 50.0 and lo[1] < 0.0 and hi[1] > 100.0
    assert hi[0] - lo[0] < 1.1 * 50 + 1.0 and hi[1] - lo[1] < 1.1 * 100 + 1.0
