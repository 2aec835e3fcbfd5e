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
    rows = {r["quantity"]: r for r in json.loads(p.stdout)["holdout"]}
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
    # the table the command prints, with its units
    p = _cli("calibrate", path, "--out", out, "--holdout", 2)
    assert p.returncode == 0, p.stderr
    assert "held-out check: the calibrated material on 2 packings it was not fitted on " \
           "(packings 1-2)" in p.stdout and "ucs [MPa]" in p.stdout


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
