"""`python -m pipeline effects` and effects in a study's provenance."""
import json
import subprocess
import sys

from conftest import copy_study
from pipeline.run.dataset import build_dataset
from pipeline.run.sweep import study_tasks
from pipeline.spec.study import load_study


def test_effects_lists_parameters_units_and_references():
    out = subprocess.run([sys.executable, "-m", "pipeline", "effects", "--json"],
                         capture_output=True, text=True, check=True).stdout
    listing = json.loads(out)
    names = [e["name"] for e in listing]
    assert names[:5] == ["weak_bedding", "foliation_stiffness", "strength_scatter",
                         "foliation_microcracks", "platen_friction"]
    for e in listing:
        assert e["reference"] and e["parameters"]
        for p in e["parameters"]:
            assert p["lo"] <= p["off"] <= p["hi"] and p["units"]
    text = subprocess.run([sys.executable, "-m", "pipeline", "effects"],
                          capture_output=True, text=True, check=True).stdout
    assert "anisotropy_ratio [1] in [0.2, 5], off at 1" in text


def test_a_study_with_effects_hashes_them_and_records_them(tmp_path):
    plain = load_study(copy_study(tmp_path))
    path = copy_study(tmp_path, effects={"platen_friction": {"friction": 0.2}})
    study = load_study(path)
    assert study.effects == {"platen_friction": {"friction": 0.2}}
    assert not set(study_tasks(study)) & set(study_tasks(plain))
    assert all(t["model"].effect_values() == study.effects
               for t in study_tasks(study).values())
    ds = build_dataset(study, [])
    assert json.loads(ds.attrs["effects"]) == {"platen_friction": {"friction": 0.2}}
