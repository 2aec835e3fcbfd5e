"""`calibrate --holdout N`: the calibrated material on packings it was not
fitted on, recorded beside the calibration; bad counts refused before anything
runs."""
import json
import subprocess
import sys

import pytest

from conftest import LAB, saved_calibration
from pipeline.run import experiment


@pytest.fixture()
def calibrated(tmp_path):
    """A tiny study with a calibration saved on its first packing, so that only
    the held-out packings run."""
    return saved_calibration(tmp_path, LAB, angle_deg=0.0, confinements_mpa=[4.0],
                             packings=1, brazilian_packings=1)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeline", *map(str, args)],
                          capture_output=True, text=True, timeout=900)


def test_the_held_out_packings_are_the_ones_after_the_calibrations(calibrated):
    path, out, study = calibrated
    p = _cli("calibrate", path, "--out", out, "--holdout", 2, "--json")
    assert p.returncode == 0, p.stderr
    rows = {r["quantity"]: r for r in json.loads(p.stdout)["holdout"]["rows"]}
    folder = out / study.name
    kept = json.loads((folder / "calibration_tiny.json").read_text())["holdout"]
    assert kept["packings"] == 2 and kept["first_packing"] == 1
    assert {r["quantity"]: r["mean"] for r in kept["rows"]} == \
        {q: r["mean"] for q, r in rows.items()}
    csv = (folder / "calibration_tiny_holdout.csv").read_text().splitlines()
    assert csv[0].startswith("quantity,lab,fitted,mean,se,n") and len(csv) == 6
    # packings 1 and 2, run here one by one outside the task cache: with two
    # packings the mean and its standard error give both values
    ucs = [experiment.run(study.spec("ucs", 0.0, 0.0, k), study.model())[0]["peak_stress_mpa"]
           for k in (1, 2)]
    u = rows["ucs"]
    assert u["n"] == 2
    assert sorted([u["mean"] - u["se"], u["mean"] + u["se"]]) == pytest.approx(sorted(ucs))
    assert u["error_pct"] == pytest.approx(100.0 * (sum(ucs) / 2 - 60.0) / 60.0)
    # the table the command prints, with its units, and again from the saved
    # calibration alone
    for extra in (["--holdout", 2], []):
        p = _cli("calibrate", path, "--out", out, *extra)
        assert p.returncode == 0, p.stderr
        assert "held-out check: the calibrated material on 2 packings it was not fitted " \
               "on (packings 1-2)" in p.stdout and "ucs [MPa]" in p.stdout


@pytest.mark.parametrize("n", [1, 101, -3])
def test_a_bad_held_out_count_is_one_line_and_nothing_is_written(calibrated, n):
    path, out, study = calibrated
    before = (out / study.name / "calibration_tiny.json").read_text()
    p = _cli("calibrate", path, "--out", out, "--holdout", n)
    assert p.returncode == 2
    assert p.stderr.strip().splitlines()[-1].startswith("error: --holdout = ")
    assert "[2, 100]" in p.stderr and "Traceback" not in p.stderr
    assert (out / study.name / "calibration_tiny.json").read_text() == before
    assert not (out / study.name / "calibration_tiny_holdout.csv").exists()


def test_a_recorded_check_that_misses_is_said_wherever_the_calibration_is_loaded(tmp_path):
    rows = [dict(quantity=q, units=u, lab=LAB[q], fitted=LAB[q], mean=LAB[q] * (1 + e / 100),
                 se=0.01, n=8, error_pct=e, error_se_pct=s, scatter_pct=5.0, status=st,
                 packings_needed=k)
            for q, u, e, s, st, k in (("ucs", "MPa", 8.9, 2.1, "unresolved", 5),
                                      ("youngs_modulus", "GPa", -1.9, 1.6, "holds", 4),
                                      ("cohesion", "MPa", 10.9, 2.7, "misses", 8),
                                      ("friction_angle", "deg", -6.4, 1.3, "unresolved", 3),
                                      ("tensile_strength", "MPa", 2.3, 10.0, "holds", 124))]
    path, out, _ = saved_calibration(
        tmp_path, LAB, holdout=dict(packings=8, first_packing=3, first_brazilian_packing=3,
                                    rows=rows, runs_computed=39, runs_cached=16))
    p = _cli("calibrate", path, "--out", out)
    assert p.returncode == 0, p.stderr
    assert ("WARNING the calibration does not hold on 8 packings it was not fitted on: "
            "cohesion +10.9 +- 2.7 %;") in p.stderr
    assert "about 8 packings" in p.stderr and "ucs +8.9" not in p.stderr
    assert "cohesion [MPa]" in p.stdout and "MISSES" in p.stdout
