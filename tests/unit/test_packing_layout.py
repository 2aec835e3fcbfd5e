"""Which packings a study's points run on: the same at every point (shared,
the sweep's default) or each point its own (per_point, as a lab's cores)."""
from pathlib import Path

import pytest

from pipeline.calibrate.saved import calibration_key
from pipeline.run.sweep import study_tasks
from pipeline.run.tasks import spec_of
from pipeline.spec.layout import POINT_STRIDE
from pipeline.spec.study import load_study, validate_study
from pipeline.workflow.synthesize import UNSEEN, unseen

STUDY = Path(__file__).parents[1] / "pipeline" / "studies" / "diag_tiny.py"
CALIBRATED = Path(__file__).parents[2] / "studies" / "quartz_schist.py"


@pytest.fixture(scope="module")
def study():
    return load_study(STUDY)


def _seeds(study):
    """{point: [seed of each packing]} of the study's tasks."""
    out = {}
    for task in study_tasks(study).values():
        spec = spec_of(task)
        out.setdefault(spec.point, []).append((spec.packing, spec.seed))
    return {p: [s for _, s in sorted(v)] for p, v in out.items()}


def test_shared_packings_are_the_same_seeds_at_every_point(study):
    assert study.packing_layout == "shared"
    seeds = _seeds(study)
    assert len(seeds) > 3
    assert all(v == [study.seed + k for k in range(study.packings)] for v in seeds.values())


def test_per_point_packings_are_a_points_own_and_fixed_by_the_point_alone(study):
    own = study.with_packing_layout("per_point")
    seeds = _seeds(own)
    # consecutive at each point, and no seed shared by two points
    assert all(v == list(range(v[0], v[0] + own.packings)) for v in seeds.values())
    every = [s for v in seeds.values() for s in v]
    assert len(every) == len(set(every)) == len(seeds) * own.packings
    # a subset (a lab's design) runs the same packings at the points it keeps
    part = _seeds(own.subset(angles_deg=[90], tests=["ucs"], packings=1))
    assert all(seeds[p][:1] == v for p, v in part.items())


def test_unseen_specimens_never_meet_the_models_packings(study):
    model = _seeds(study.with_packing_layout("per_point"))
    rock = unseen(study, 3, offset=2000)
    assert rock.packing_layout == "per_point"
    specimens = _seeds(rock)
    assert not {s for v in model.values() for s in v} & {s for v in specimens.values() for s in v}
    # the offsets of unseen sets stay below the stride that separates points
    assert UNSEEN + 2000 + rock.packings < POINT_STRIDE


def test_the_layout_is_part_of_a_calibrations_identity_only_when_not_the_default(study):
    schist = load_study(CALIBRATED)
    assert calibration_key(schist.with_packing_layout("per_point")) != calibration_key(schist)
    own = study.with_packing_layout("per_point")
    assert "packing_layout" not in study.to_json() and '"per_point"' in own.to_json()


def test_an_unknown_layout_is_refused_naming_the_field_and_the_choices(study):
    with pytest.raises(ValueError, match="packing_layout = 'random' is not one of shared, "
                                         "per_point"):
        study.with_packing_layout("random")
    d = dict(name="x", material=study.material, angles_deg=[0], packing_layout="each")
    with pytest.raises(ValueError, match="packing_layout = 'each'"):
        validate_study(d)
