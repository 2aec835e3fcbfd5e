"""compare and synthesize on the tiny study: the model against itself is a
perfect fit; against data with a hidden effect it fails where the effect acts."""
import json
import math
import subprocess
import sys

import pytest
import xarray as xr

from pipeline.loop.compare import compare, metrics
from pipeline.spec.measurements import load_measurements
from pipeline.workflow.synthesize import synthetic_rows, write_csv
from conftest import STUDY


def test_the_model_against_its_own_noise_free_output_fits_exactly(local_run, tmp_path):
    _, summary = local_run
    with xr.open_dataset(summary["output"]) as ds:
        ds = ds.load()
    path = write_csv(synthetic_rows(ds, 0.0, 0), tmp_path / "self.csv", "noise-free")
    rows = compare(ds, load_measurements(path))
    assert len(rows) == 8          # 2 angles x (UCS peak + E, biaxial peak, Brazilian)
    for r in rows:
        assert abs(r["residual"]) <= 1e-5 * abs(r["measured"]), r
        assert not r["fails"]
    m = metrics(rows)
    assert m["overall"]["failing"] == 0 and m["overall"]["weighted_rmse"] < 1e-4
    assert set(m["per_quantity"]) == {"peak_stress", "youngs_modulus", "tensile_strength"}
    assert set(m["per_angle"]) == {"0", "60"}


def test_noise_is_seeded_and_relative(local_run):
    _, summary = local_run
    with xr.open_dataset(summary["output"]) as ds:
        ds = ds.load()
    a, b, c = (synthetic_rows(ds, 0.03, seed) for seed in (7, 7, 8))
    truth = synthetic_rows(ds, 0.0, 0)
    assert a == b and a != c
    for row, exact in zip(a, truth):
        assert math.isclose(row[5], 0.03 * exact[4])          # std = noise x value
        assert abs(row[4] / exact[4] - 1) < 0.15               # within 5 sigma


@pytest.mark.parametrize("row, needle", [
    ("ucs,45,0,peak_stress,30,,", r"no 45 deg angle \(it has 0, 60\)"),
    # a sweep runs standard specimens only; diagnose runs any
    ("ucs,0,0,peak_stress,60,,1", "slenderness 2 only, the measurement 1; diagnose and "
                                 "improve run"),
])
def test_a_measurement_off_the_model_grid_names_its_line(local_run, tmp_path, row, needle):
    _, summary = local_run
    path = tmp_path / "lab.csv"
    path.write_text("test,angle_deg,confinement_mpa,quantity,value,std,slenderness\n"
                    f"ucs,0,0,peak_stress,40,,\n{row}\n")
    with xr.open_dataset(summary["output"]) as ds:
        with pytest.raises(ValueError, match="line 3 .*" + needle):
            compare(ds.load(), load_measurements(path))


def test_synthesize_and_compare_commands(local_run, tmp_path):
    _, summary = local_run
    syn = tmp_path / "hidden.csv"
    cmd = [sys.executable, "-m", "pipeline", "synthesize", str(STUDY), "--effect",
           "platen_friction", "--param", "friction=0.4", "--noise", "0.0", "--out", str(syn),
           "--workdir", str(tmp_path / "work"), "--no-progress", "--json"]
    res = json.loads(subprocess.run(cmd, capture_output=True, text=True, check=True)
                     .stdout)
    assert res["rows"] == 8 and res["effects"] == {"platen_friction": {"friction": 0.4}}
    assert "hidden effect platen_friction" in syn.read_text().splitlines()[0]
    cmp_ = subprocess.run([sys.executable, "-m", "pipeline", "compare", summary["output"],
                           "--measurements", str(syn), "--out", str(tmp_path / "cmp"),
                           "--json"], capture_output=True, text=True, check=True)
    result = json.loads(cmp_.stdout)
    per = result["metrics"]["per_quantity"]
    # platen friction acts on the compression tests, not on the Brazilian disc
    assert per["peak_stress"]["rms_rel_error"] > 0.02
    assert per["tensile_strength"]["rms_rel_error"] < 1e-6
    assert (tmp_path / "cmp" / "where_it_fails.png").stat().st_size > 10_000
    bad = subprocess.run([sys.executable, "-m", "pipeline", "synthesize", str(STUDY),
                          "--effect", "platen_friction", "--param", "friction=2",
                          "--out", str(tmp_path / "x.csv")], capture_output=True, text=True)
    assert bad.returncode == 2 and "friction = 2.0 is outside" in bad.stderr
    assert not (tmp_path / "x.csv").exists()


def test_synthesize_measures_only_the_chosen_points(tmp_path):
    syn = tmp_path / "ucs0.csv"
    base = [sys.executable, "-m", "pipeline", "synthesize", str(STUDY), "--out", str(syn),
            "--workdir", str(tmp_path / "work"), "--no-progress"]
    res = json.loads(subprocess.run(base + ["--angles", "0", "--tests", "ucs", "--json"],
                                    capture_output=True, text=True, check=True)
                     .stdout)
    assert res["rows"] == 2
    rows = [m for m in load_measurements(syn)]
    assert {(m.test, m.angle_deg, m.quantity) for m in rows} == {
        ("ucs", 0.0, "peak_stress"), ("ucs", 0.0, "youngs_modulus")}
    bad = subprocess.run(base[:5] + ["--out", str(tmp_path / "y.csv"), "--angles", "10"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "angles_deg: 10 is not in the study's grid (0, 60)" in bad.stderr
    assert not (tmp_path / "y.csv").exists()
    bad = subprocess.run(base[:5] + ["--out", str(tmp_path / "y.csv"), "--specimens", "1"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "--specimens = 1 is outside the allowed range [2, 100]" \
        in bad.stderr
    assert not (tmp_path / "y.csv").exists()


def test_synthesize_measures_specimens_as_a_lab_does(tmp_path):
    """--specimens 2: one row per specimen, on packings the model never ran,
    which the measurements file turns into one point of two specimens."""
    syn = tmp_path / "two.csv"
    subprocess.run([sys.executable, "-m", "pipeline", "synthesize", str(STUDY), "--out",
                    str(syn), "--workdir", str(tmp_path / "work"), "--no-progress",
                    "--angles", "0", "--tests", "ucs", "--specimens", "2", "--noise", "0"],
                   capture_output=True, text=True, check=True)
    text = syn.read_text()
    assert "packing seeds from 1000, one row per specimen" in text
    assert len([ln for ln in text.splitlines() if ln.startswith("ucs,")]) == 4
    peak = next(m for m in load_measurements(syn) if m.quantity == "peak_stress")
    assert peak.n == 2 and peak.scatter > 0
    assert peak.std == pytest.approx(peak.scatter / math.sqrt(2), rel=1e-12)


def test_synthesize_measures_short_specimens_beside_the_grid(tmp_path):
    """--ucs-slenderness 1: UCS rows on specimens as high as wide at every
    angle, beside the standard ones whose rows are those the grid alone gives."""
    base = [sys.executable, "-m", "pipeline", "synthesize", str(STUDY), "--workdir",
            str(tmp_path / "work"), "--no-progress", "--tests", "ucs", "--noise", "0.03"]
    plain, shaped = tmp_path / "plain.csv", tmp_path / "shaped.csv"
    subprocess.run(base + ["--out", str(plain)], capture_output=True, text=True, check=True)
    subprocess.run(base + ["--out", str(shaped), "--ucs-slenderness", "1"],
                   capture_output=True, text=True, check=True)
    standard = [ln + "," for ln in plain.read_text().splitlines() if ln.startswith("ucs,")]
    assert [ln for ln in shaped.read_text().splitlines()
            if ln.startswith("ucs,") and ln.endswith(",")] == standard
    short = [m for m in load_measurements(shaped) if m.slenderness == 1.0]
    # a modulus the tiny specimen's few records cannot measure is no measurement
    assert {(0.0, "peak_stress"), (60.0, "peak_stress")} <= {
        (m.angle_deg, m.quantity) for m in short} <= {
        (a, q) for a in (0.0, 60.0) for q in ("peak_stress", "youngs_modulus")}
    bad = subprocess.run(base + ["--out", str(tmp_path / "y.csv"), "--ucs-slenderness", "0.1"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "--ucs-slenderness = 0.1 is outside the allowed range " \
        "[0.5, 3]" in bad.stderr
    assert not (tmp_path / "y.csv").exists()


def test_replicate_specimens_set_their_scatter_against_the_packings(local_run, tmp_path):
    """Three UCS specimens at 0 deg: one point, with the scatter between them
    beside the model's scatter between packings (the tiny study has one
    packing, so its scatter is zero there)."""
    _, summary = local_run
    with xr.open_dataset(summary["output"]) as ds:
        ds = ds.load()
    path = tmp_path / "replicates.csv"
    path.write_text("test,angle_deg,confinement_mpa,quantity,value,std\n"
                    "ucs,0,0,peak_stress,40,\nucs,0,0,peak_stress,44,\n"
                    "ucs,0,0,peak_stress,48,\nucs,60,0,peak_stress,45,\n")
    rows = compare(ds, load_measurements(path))
    assert [r["specimens"] for r in rows] == [3, 1]
    assert rows[0]["measured"] == 44.0 and rows[0]["specimen_scatter"] == 4.0
    assert rows[0]["measured_std"] == pytest.approx(4.0 / math.sqrt(3), rel=1e-12)
    scatter = metrics(rows)["per_quantity"]["peak_stress"]
    assert scatter["replicated_points"] == 1
    assert scatter["specimen_scatter_rel"] == pytest.approx(4.0 / 44.0, rel=1e-12)
    assert scatter["packing_scatter_rel"] == 0.0
