"""The platen speed of a study: one for every test, or one per test."""
import dataclasses
import runpy
from pathlib import Path

import pytest

from pipeline.spec.study import validate_study

STUDY = Path(__file__).parents[1] / "pipeline" / "studies" / "diag_tiny.py"


def _study(**changes):
    d = runpy.run_path(str(STUDY))["STUDY"]
    return validate_study(dict(d, **changes), STUDY.parent)


def test_one_speed_drives_every_test():
    study = _study(platen_speed=0.03)
    assert {t: study.spec(t, 0.0, 2.0 if t == "triaxial" else 0.0).platen_speed
            for t in ("ucs", "triaxial", "brazilian")} == dict(ucs=0.03, triaxial=0.03,
                                                               brazilian=0.03)


def test_a_speed_per_test_reaches_its_tests_and_the_rest_keep_the_default():
    study = _study(platen_speed=dict(triaxial=0.04))
    assert study.spec("triaxial", 0.0, 2.0).platen_speed == 0.04
    assert study.spec("ucs", 0.0).platen_speed == 0.01
    assert study.spec("brazilian", 0.0).platen_speed == 0.01


@pytest.mark.parametrize("speed, needle", [
    (dict(triaxial=0.0), "platen_speed[triaxial] = 0.0 m/s is outside the allowed range (0, 10]"),
    (dict(shear=0.01), "platen_speed: unknown test 'shear'"),
    (-1.0, "platen_speed[ucs] = -1.0 m/s is outside"),
])
def test_a_bad_speed_is_named(speed, needle):
    with pytest.raises(ValueError) as err:
        _study(platen_speed=speed)
    assert needle in str(err.value)


def test_the_jaws_reach_the_brazilian_test_only():
    """The other tests' task ids must not depend on the Brazilian platens, so
    switching the jaws recomputes the discs alone."""
    from pipeline.run.tasks import make_task, task_id
    flat, curved = _study(), _study(brazilian_jaws="curved")
    assert curved.spec("brazilian", 0.0).brazilian_jaws == "curved"
    for test, conf in (("ucs", 0.0), ("triaxial", 2.0)):
        assert curved.spec(test, 0.0, conf).brazilian_jaws == "flat"
        assert (task_id(make_task(curved.spec(test, 0.0, conf), curved.model()))
                == task_id(make_task(flat.spec(test, 0.0, conf), flat.model())))
    with pytest.raises(ValueError, match="brazilian_jaws applies to the brazilian test only"):
        dataclasses.replace(curved.spec("ucs", 0.0), brazilian_jaws="curved").validate()
