"""No silent misfit: a calibration that missed the lab says so wherever it is
used, and the loop refuses it unless told to accept it."""
import json
import subprocess
import sys

import pytest

from conftest import LAB, saved_calibration
from pipeline.calibrate import saved
from pipeline.calibrate.stages import TOLERANCE

# the quartz schist's tiny calibration as it missed: UCS -42 %, c -23 %, sigma_t +25 %
MISSED = dict(LAB, ucs=34.8, cohesion=8.47, tensile_strength=8.31)


def test_misfits_name_each_quantity_beyond_the_tolerance():
    result = dict(resolution="tiny", lab=LAB, model=dict(MISSED, youngs_modulus=33.0 * 1.049))
    assert saved.misfits(result) == dict(ucs=-42.0, cohesion=-23.0, tensile_strength=24.96)
    rows = {r["quantity"]: r for r in saved.calibration_table(result)}
    assert not rows["youngs_modulus"]["missed"] and rows["ucs"]["missed"]
    text = saved.misfit_text(result)
    assert "'tiny' calibration missed the lab by more than 5 %" in text
    assert "ucs -42.0 %" in text and "youngs_modulus" not in text
    assert saved.misfits(dict(resolution="quick", lab=LAB, model=LAB)) == {}
    assert saved.misfit_text(dict(resolution="quick", lab=LAB, model=LAB)) == ""
    assert TOLERANCE == 0.05


@pytest.fixture()
def missed_study(tmp_path):
    """A study whose saved calibration missed the lab, so that nothing has to run."""
    path, out, _ = saved_calibration(tmp_path, MISSED)
    return path, out


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeline", *map(str, args)],
                          capture_output=True, text=True, timeout=600)


@pytest.mark.parametrize("command", [["diagnose"], ["improve", "--effect", "platen_friction"]])
def test_the_loop_refuses_a_calibration_that_missed(missed_study, tmp_path, command):
    path, out = missed_study
    p = _cli(command[0], path, "--measurements", tmp_path / "lab.csv", "--out", out,
             *command[1:])
    assert p.returncode == 2, p.stderr
    last = p.stderr.strip().splitlines()[-1]
    assert last.startswith("error:") and "ucs -42.0 %" in last and "--accept-misfit" in last
    assert "Traceback" not in p.stderr
    assert not (out / "tiny_study" / "diagnosis").exists()


def test_calibrate_shows_what_the_calibration_missed(missed_study):
    path, out = missed_study
    p = _cli("calibrate", path, "--out", out)
    assert p.returncode == 0, p.stderr
    assert "MISSED" in p.stdout and "--accept-misfit" in p.stdout
    assert "WARNING the 'tiny' calibration missed the lab" in p.stderr
    js = json.loads(_cli("calibrate", path, "--out", out, "--json").stdout)
    assert js["misfits"] == dict(ucs=-42.0, cohesion=-23.0, tensile_strength=24.96)


def test_accept_misfit_goes_on_and_says_so(missed_study, tmp_path):
    path, out = missed_study
    p = _cli("diagnose", path, "--measurements", tmp_path / "lab.csv", "--out", out,
             "--effects", "platen_friction", "--accept-misfit", "--json")
    assert p.returncode == 0, p.stderr
    result = json.loads(p.stdout)
    assert result["calibration_misfits_pct"]["ucs"] == -42.0
    # the loop's model runs packings of its own at each point unless told otherwise
    assert result["packing_layout"] == "per_point"
    report = (out / "tiny_study" / "diagnosis" / "report.md").read_text()
    assert "**WARNING** the 'tiny' calibration missed the lab" in report and "ucs -42.0 %" in report
    # the same warning heads the command's own output (its runs now from the cache)
    p = _cli("diagnose", path, "--measurements", tmp_path / "lab.csv", "--out", out,
             "--effects", "platen_friction", "--accept-misfit", "--no-progress")
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("WARNING the 'tiny' calibration missed the lab (accepted with "
                               "--accept-misfit): ucs -42.0 %")
