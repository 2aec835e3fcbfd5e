"""Where a sweep's results go: the paper resolution's in the study folder, a
coarser one's in a subfolder named after it."""
from pathlib import Path
from types import SimpleNamespace

from pipeline.workflow.study import output_dir, sweep_dir


def test_paper_results_sit_in_the_study_folder_and_coarser_ones_beside_them():
    folder = output_dir(SimpleNamespace(name="schist"), "out")
    assert folder == Path("out") / "schist"
    assert sweep_dir(SimpleNamespace(resolution="paper"), folder) == folder
    assert sweep_dir(SimpleNamespace(resolution="quick"), folder) == folder / "quick"
    assert sweep_dir(SimpleNamespace(resolution="tiny"), folder) == folder / "tiny"
