"""The rows a diagnosis compares: the user's measurements and, where they do
not measure a point themselves, the calibration's own lab rows."""
from pathlib import Path

from pipeline.loop.diagnose import diagnosis_rows
from pipeline.spec.measurements import load_measurements
from pipeline.spec.study import load_study

STUDY = Path(__file__).parents[2] / "studies" / "quartz_schist.py"


def test_the_calibration_rows_join_where_the_measurements_are_silent(tmp_path):
    f = tmp_path / "m.csv"
    f.write_text("test,angle_deg,confinement_mpa,quantity,value,std\n"
                 "ucs,0,0,peak_stress,61,\nucs,90,0,peak_stress,70,\n")
    study = load_study(STUDY, "quick")
    rows = diagnosis_rows(study, load_measurements(f))
    got = {(r["m"].test, r["m"].angle_deg, r["m"].confinement_mpa, r["m"].quantity,
            r["source"]) for r in rows if r["m"].test != "brazilian"}
    assert got == {("ucs", 0.0, 0.0, "peak_stress", "measurements"),
                   ("ucs", 90.0, 0.0, "peak_stress", "measurements"),
                   ("ucs", 0.0, 0.0, "youngs_modulus", "calibration"),
                   ("triaxial", 0.0, 2.0, "peak_stress", "calibration"),
                   ("triaxial", 0.0, 4.0, "peak_stress", "calibration"),
                   ("triaxial", 0.0, 6.0, "peak_stress", "calibration")}
    # the user's own 0 deg UCS peak is kept, not the lab file's 59.84 MPa
    assert next(r["m"].value for r in rows if r["m"].test == "ucs" and
                r["m"].angle_deg == 0 and r["m"].quantity == "peak_stress") == 61.0
    assert [r["source"] for r in rows if r["m"].test == "brazilian"] == ["calibration"]
    assert len(diagnosis_rows(study, load_measurements(f), calibration_data=False)) == 2
