"""Study.subset: part of a study's grid, as a lab would measure it."""
from pathlib import Path

import pytest

from pipeline.run.sweep import study_tasks
from pipeline.spec.study import load_study

STUDY = Path(__file__).parents[1] / "pipeline" / "studies" / "diag_tiny.py"


@pytest.fixture(scope="module")
def study():
    return load_study(STUDY)


def test_a_subset_keeps_the_chosen_points_and_their_task_ids(study):
    part = study.subset(angles_deg=[90, 0], confinements_mpa=[0], tests=["ucs", "brazilian"],
                        packings=1)
    assert part.angles_deg == (0.0, 90.0) and part.confinements_mpa == (0.0,)
    assert part.tests == ("ucs", "brazilian") and part.packings == 1
    full, sub = study_tasks(study), study_tasks(part)
    # 2 angles x (UCS + Brazilian) x 1 packing, each the same task as in the full grid
    assert len(sub) == 4 and set(sub) <= set(full)


def test_triaxial_leaves_a_subset_without_confinement(study):
    assert study.subset(confinements_mpa=[0]).tests == ("ucs", "brazilian")


@pytest.mark.parametrize("kwargs, needle", [
    (dict(angles_deg=[30]), r"angles_deg: 30 is not in the study's grid \(0, 45, 90\)"),
    (dict(confinements_mpa=[2]), r"confinements_mpa: 2 is not in the study's grid"),
    (dict(tests=["shear"]), r"tests: 'shear' is not in the study's grid \('ucs', 'triaxial', 'brazilian'\)"),
    (dict(packings=3), r"packings = 3 is outside the study's range \[1, 2\]"),
    (dict(tests=["triaxial"], confinements_mpa=[0]), "holds no virtual test"),
])
def test_a_point_outside_the_grid_is_named(study, kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        study.subset(**kwargs)


def test_more_packings_keep_the_first_ones_and_add_others(study):
    """The loop's --packings: the study's packings are the first of the new
    ones, so a diagnosis on more packings reuses every task it ran."""
    for layout in ("shared", "per_point"):
        some = study.with_packing_layout(layout)
        more = some.with_packings(2 * study.packings)
        assert more.packings == 2 * study.packings
        assert set(study_tasks(some)) < set(study_tasks(more))
        assert len(study_tasks(more)) == 2 * len(study_tasks(some))
    for bad in (0, 1001, 2.5):
        with pytest.raises(ValueError, match="packings"):
            study.with_packings(bad)
