"""The calibrated quartz schist measured as a lab would measure it (slow): at
every layering angle its elastic constants are those of a solid and its crack
thresholds come in the order rock shows them."""
from pathlib import Path

import pytest

from dem_core.model import Model
from pipeline.calibrate.saved import load_saved
from pipeline.run import experiment
from pipeline.spec.microparameters import to_material
from pipeline.spec.study import load_study

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module", params=["quick", "paper"])
def schist(request):
    study = load_study(ROOT / "studies" / "quartz_schist.py", request.param)
    saved = load_saved(study, ROOT / "results" / "quartz_schist")
    assert saved is not None, (f"the {request.param} calibration in results/quartz_schist/ "
                               "is out of date")
    return study, Model.of(to_material(saved["material"]))


@pytest.mark.slow
@pytest.mark.parametrize("angle", [0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0])
def test_elastic_constants_and_crack_thresholds_at_every_angle(schist, angle):
    study, model = schist
    rec, _ = experiment.run(study.spec("ucs", angle, 0.0, 0), model)
    assert 0.0 <= rec["poisson_ratio"] <= 0.5, rec["poisson_ratio"]
    assert rec["youngs_modulus_gpa"] > 0
    assert 0 < rec["crack_initiation_stress_mpa"] < rec["crack_damage_stress_mpa"]
    assert rec["crack_damage_stress_mpa"] <= rec["peak_stress_mpa"]
