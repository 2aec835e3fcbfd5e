"""Figures without pyplot: a ``matplotlib.figure.Figure`` chooses no backend and
keeps no global state, so importing the report changes nothing in a notebook
(whose own inline plots stay as they were) and a script writes PNGs headless."""
import io
from pathlib import Path

from matplotlib.figure import Figure


class ReportFigure(Figure):
    """A Figure that Jupyter shows inline (as the value of a cell or with
    ``display``) whatever the notebook's matplotlib backend."""

    def _repr_png_(self):
        buf = io.BytesIO()
        self.savefig(buf, format="png", dpi=100)
        return buf.getvalue()


def new_figure(**kw):
    return ReportFigure(**kw)


def save(fig, path, dpi=150):
    """Write ``fig`` to ``path`` (its folder made if needed); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path
