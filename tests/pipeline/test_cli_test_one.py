"""`python -m pipeline test-one`: one clear line and exit 2 for bad input; a
real tiny run otherwise."""
import json
import subprocess
import sys

import pytest


def cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeline", *args], capture_output=True,
                          text=True, timeout=600)


@pytest.mark.parametrize("args, field", [
    (["--test", "ucs", "--angle", "95"], "angle"),
    (["--test", "ucs", "--angle", "-1"], "angle"),
    (["--test", "triaxial", "--angle", "30", "--confinement", "-2"], "confinement"),
    (["--test", "brazilian", "--angle", "30", "--confinement", "2"], "confinement"),
    (["--test", "triaxial", "--angle", "30"], "confinement"),
    (["--test", "shear", "--angle", "30"], "test"),
    (["--test", "ucs", "--angle", "abc"], "angle"),
    (["--test", "ucs", "--angle", "10", "--resolution", "huge"], "resolution"),
])
def test_bad_arguments_exit_2_with_one_line(args, field):
    out = cli("test-one", *args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0] and "Traceback" not in out.stderr
    assert out.stdout == ""


def test_tiny_ucs_prints_properties_and_json(tmp_path):
    fig = tmp_path / "ucs.png"
    out = cli("test-one", "--test", "ucs", "--angle", "45", "--resolution", "tiny",
              "--figure", str(fig), "--json")
    assert out.returncode == 0, out.stderr
    rec = json.loads(out.stdout.strip().splitlines()[-1])
    assert rec["test"] == "ucs" and rec["angle_deg"] == 45 and rec["resolution"] == "tiny"
    assert rec["peak_stress_mpa"] > 0 and rec["youngs_modulus_gpa"] > 0
    assert rec["cracks"]["total"] == rec["cracks"]["tension"] + rec["cracks"]["shear"]
    assert "MPa" in out.stdout and "GPa" in out.stdout
    assert fig.read_bytes()[:4] == b"\x89PNG"
