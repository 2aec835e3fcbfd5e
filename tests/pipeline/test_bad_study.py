"""Every bad study: exit 2, one clear line naming the field, nothing written."""
import subprocess
import sys

import pytest

from conftest import copy_study

ROCK = dict(emod_gpa=30.0, kratio=2.0, tensile_strength_mpa=10.0, cohesion_mpa=50.0,
            friction_angle_deg=30.0, friction=0.5, bonded_fraction=0.9)


INTERFACE = dict(ROCK, normal_stiffness_gpa_per_m=6e4, shear_stiffness_gpa_per_m=3e4)
del INTERFACE["emod_gpa"], INTERFACE["kratio"]


def material(**fam_changes):
    fam = dict(ROCK, **fam_changes)
    return dict(mica_mica=fam, quartz_quartz=ROCK, mica_quartz=INTERFACE)


CASES = [
    (dict(angles_deg=[0, 95]), "angles_deg"),
    (dict(angles_deg=[0, 30, 30]), "duplicate angle"),
    (dict(confinements_mpa=[0, -2]), "confinements_mpa"),
    (dict(tests=["ucs", "direct_shear"]), "direct_shear"),
    (dict(material=material(bonded_fraction=1.2)), "bonded_fraction"),
    (dict(radii_mm=(0.6, 0.4)), "min radius"),
    (dict(material=material(emod_gpa=0.0)), "emod_gpa"),
    (dict(material=dict(material(), density=-1.0)), "density"),
    (dict(material=material(tensile_strength_mpa=-3.0)), "tensile_strength_mpa"),
    (dict(material=material(fracture_energy_j_per_m2=-5.0)),
     "mica_mica.fracture_energy_j_per_m2 = -5.0 J/m2 is outside the allowed range [0, "),
    (dict(material={"mica_mica": ROCK, "quartz_quartz": ROCK}), "mica_quartz"),
    (dict(material=material(cohesoin_mpa=3.0)), "cohesoin_mpa"),
    (dict(anglse_deg=[0]), "anglse_deg"),
    (dict(material=material(emod_gpa="30")), "emod_gpa"),
    (dict(material=dict(material(), mica_quartz=ROCK)),
     "mica_quartz.emod_gpa: the mica-quartz interface is a surface"),
    (dict(material=dict(material(),
                        mica_quartz=dict(INTERFACE, normal_stiffness_gpa_per_m=-1.0))),
     "mica_quartz.normal_stiffness_gpa_per_m = -1.0 GPa/m is outside the allowed range"),
    (dict(packings="three"), "packings"),
    (dict(angles_deg=[]), "angles_deg"),
    (dict(effects={"weak_bedding": {"strength_ratio": 3.0}}), "strength_ratio = 3"),
    (dict(effects={"gravity": {}}), "unknown effect 'gravity'"),
    (dict(calibration=dict(measurements="missing.csv")), "missing.csv"),
    (dict(brazilian_jaws="round"), "brazilian_jaws = 'round' is not one of flat, curved"),
    (dict(lateral_boundary="latex"),
     "lateral_boundary = 'latex' is not one of walls, membrane"),
    (dict(packing_layout="random"), "packing_layout = 'random' is not one of shared, per_point"),
]


@pytest.mark.parametrize("changes, needle", CASES)
def test_bad_study_exits_2_with_one_line_and_writes_nothing(tmp_path, changes, needle):
    path = copy_study(tmp_path, **changes)
    out = tmp_path / "results"
    p = subprocess.run([sys.executable, "-m", "pipeline", "run", str(path), "--out", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in p.stderr, p.stderr
    assert not out.exists()


def test_unreachable_scheduler_is_a_clear_error(tmp_path):
    from conftest import STUDY
    out = tmp_path / "results"
    p = subprocess.run([sys.executable, "-m", "pipeline", "run", str(STUDY), "--out", str(out),
                        "--scheduler", "tcp://127.0.0.1:1"], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.strip().splitlines()[-1].startswith("error: cannot reach the dask scheduler")
    assert not out.exists()
