"""The quartz-schist analysis notebook runs top to bottom on a study dataset."""
from pathlib import Path

import pytest

from conftest import copy_study

NOTEBOOK = Path(__file__).parents[2] / "studies" / "quartz_schist" / "analysis.ipynb"


def test_analysis_notebook_runs_on_a_tiny_dataset(local_run, tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    _, summary = local_run
    monkeypatch.setenv("QS_DATASET", summary["output"])
    nb = nbformat.read(NOTEBOOK, as_version=4)
    before = sorted(p.name for p in NOTEBOOK.parent.iterdir())
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(NOTEBOOK.parent)}}).execute()
    errors = [o for c in nb.cells for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors, errors
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code"
                   for o in c.get("outputs", []))
    assert "tiny_study.nc: resolution tiny" in text
    assert "UCS minimum at" in text
    # every figure cell shows its figure inline (importing the report must not
    # switch the notebook's backend), drawn from the netCDF alone
    figure_cells = [c for c in nb.cells if c.cell_type == "code"
                    and ("figure(" in c.source or "plt.subplots" in c.source)]
    assert len(figure_cells) == 4
    for cell in figure_cells:
        assert any("image/png" in o.get("data", {}) for o in cell.outputs), cell.source
    assert sorted(p.name for p in NOTEBOOK.parent.iterdir()) == before   # nothing written


def test_diagnosis_notebook_walks_the_loop_on_a_tiny_study(tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    walkthrough = NOTEBOOK.parent / "diagnosis.ipynb"
    # weak bedding's signature lies at oblique angles, 60 deg most
    study = copy_study(tmp_path, Path(__file__).parent / "studies" / "diag_tiny.py",
                       angles_deg=[0, 60, 90])
    monkeypatch.setenv("DG_STUDY", str(study))
    monkeypatch.setenv("DG_RESOLUTION", "tiny")
    monkeypatch.setenv("DG_OUT", str(tmp_path))
    monkeypatch.setenv("DG_EFFECT", "weak_bedding")
    monkeypatch.setenv("DG_ANGLES", "0,60,90")
    nb = nbformat.read(walkthrough, as_version=4)
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(walkthrough.parent)}}).execute()
    errors = [o for c in nb.cells for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors, errors
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code"
                   for o in c.get("outputs", []))
    assert "hidden: weak_bedding with strength_ratio = 0.525" in text
    where = next(c for c in nb.cells if "where_it_fails_figure(diag" in c.source)
    assert any("image/png" in o.get("data", {}) for o in where.outputs)
    assert "verdict: missing effect: weak_bedding" in text
    assert "added weak_bedding: strength_ratio =" in text
    folder = tmp_path / "diag_tiny" / "diagnosis_walkthrough"
    assert "## What was added: weak_bedding" in (folder / "report.md").read_text()
    assert (folder / "error_fall.png").stat().st_size > 10_000
