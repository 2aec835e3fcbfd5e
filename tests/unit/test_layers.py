"""The pipeline's architecture, checked: imports point one way, from the
command line down to the specification, and no module grows past the size a
reader takes in at once."""
from pathlib import Path

import pytest

from helpers import benchmark_module

ROOT = Path(__file__).resolve().parents[2]
# lower layers first; a package may import only packages of lower layers
LAYERS = (("spec",), ("run",), ("calibrate", "analysis", "loop"), ("report",),
          ("workflow",), ("cli",), ("__main__",))
MAX_LINES = 300


def _graph():
    return benchmark_module("import_graph")


def test_every_subpackage_has_a_layer():
    layered = {p for layer in LAYERS for p in layer}
    packages = {p.name for p in (ROOT / "pipeline").iterdir()
                if (p / "__init__.py").is_file()} | {"__main__"}
    assert packages == layered


def test_imports_point_down_the_layers_only():
    level = {p: k for k, layer in enumerate(LAYERS) for p in layer}
    edges = _graph().package_edges(ROOT)
    assert ("run", "spec") in edges            # the graph sees real imports
    upward = [(a, b) for a, b in edges if level[b] >= level[a]]
    assert not upward, f"imports that point up or sideways: {upward}"


def test_the_graph_reads_imports_inside_functions(tmp_path):
    (tmp_path / "pipeline" / "run").mkdir(parents=True)
    (tmp_path / "pipeline" / "analysis").mkdir()
    for f in ("__init__.py", "run/__init__.py", "analysis/__init__.py", "analysis/a.py"):
        (tmp_path / "pipeline" / f).write_text("")
    (tmp_path / "pipeline" / "run" / "x.py").write_text(
        "def f():\n    from pipeline.analysis import a\n")
    assert _graph().package_edges(tmp_path) == [("run", "analysis")]


@pytest.mark.parametrize("path", sorted((ROOT / "pipeline").rglob("*.py")),
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_no_module_is_too_long_to_read_whole(path):
    assert len(path.read_text().splitlines()) <= MAX_LINES
