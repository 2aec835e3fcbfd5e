"""The measurements CSV: the paper's data loads; every malformed line is an
error naming the line."""
from pathlib import Path

import numpy as np
import pytest

from pipeline.spec.measurements import calibration_targets, load_measurements
from pipeline.spec.envelope import mohr_coulomb

LAB = Path(__file__).parents[2] / "studies" / "quartz_schist" / "lab_0deg.csv"
HEADER = "test,angle_deg,confinement_mpa,quantity,value,std\n"


def test_paper_lab_data_loads_with_units_and_its_envelope():
    rows = load_measurements(LAB)
    peaks = sorted((m.confinement_mpa, m.value) for m in rows if m.quantity == "peak_stress")
    assert peaks == [(0, 59.84), (2, 95.23), (4, 102.66), (6, 117.51)]
    units = {m.quantity: m.units for m in rows}
    assert units["peak_stress"] == "MPa" and units["youngs_modulus"] == "GPa"
    assert [m.value for m in rows if m.test == "brazilian"] == [6.65]
    assert all(np.isnan(m.std) for m in rows)
    # the envelope rows are the Mohr-Coulomb fit of the triaxial rows (Table 2 from Table 1)
    envelope = {m.quantity: m.value for m in rows if m.test == "envelope"}
    c, phi, _, _ = mohr_coulomb(*map(np.array, zip(*peaks)))
    assert round(c, 2) == envelope["cohesion"]
    assert phi == pytest.approx(envelope["friction_angle"], abs=0.01)


@pytest.mark.parametrize("rows, needle", [
    ("shear,0,0,peak_stress,50,\n", "unknown test"),
    ("ucs,0,0,strength,50,\n", "unknown quantity"),
    ("brazilian,0,2,tensile_strength,6,\n", "no confinement"),
    ("ucs,0,0,peak_stress,-5,\n", "negative peak_stress"),
    ("ucs,0,0,peak_stress,fifty,\n", "not a number"),
    ("ucs,95,0,peak_stress,50,\n", "angle_deg"),
    ("triaxial,0,,peak_stress,50,\n", "confinement_mpa > 0"),
    ("ucs,0,0,peak_stress,50,-1\n", "std"),
])
def test_malformed_row_names_its_line(tmp_path, rows, needle):
    f = tmp_path / "m.csv"
    f.write_text("# comment\n" + HEADER + rows)
    with pytest.raises(ValueError, match="line [0-9]+") as err:
        load_measurements(f)
    assert needle in str(err.value)


def test_missing_column_and_empty_file(tmp_path):
    f = tmp_path / "m.csv"
    f.write_text("test,angle_deg,quantity,value\nucs,0,peak_stress,50\n")
    with pytest.raises(ValueError, match="missing column 'confinement_mpa'"):
        load_measurements(f)
    f.write_text("# nothing here\n\n")
    with pytest.raises(ValueError, match="empty file"):
        load_measurements(f)


def test_replicate_specimens_are_one_point_with_their_scatter(tmp_path):
    """Three UCS specimens at 30 deg: the mean, the sample std between them, the
    standard error of the mean, and how many there were."""
    f = tmp_path / "m.csv"
    f.write_text(HEADER + "ucs,30,0,peak_stress,50,\nucs,30,0,peak_stress,55,\n"
                 "brazilian,30,,tensile_strength,6.1,0.2\nucs,30,0,peak_stress,60,\n")
    ucs, braz = load_measurements(f)
    assert (ucs.n, ucs.value, ucs.scatter, ucs.line) == (3, 55.0, 5.0, 2)
    assert ucs.std == pytest.approx(5.0 / np.sqrt(3), rel=1e-12)
    assert braz.n == 1 and braz.std == 0.2 and np.isnan(braz.scatter)
    f.write_text(HEADER + "ucs,30,0,peak_stress,50,1\nucs,30,0,peak_stress,60,1\n")
    (both,) = load_measurements(f)
    # each specimen's own error is already part of the scatter: not added again
    assert both.std == pytest.approx(np.sqrt(50.0 / 2), rel=1e-12)


def test_a_lab_file_without_envelope_rows_calibrates_on_their_fit(tmp_path):
    """Tables 1 and 3 only: cohesion and friction angle come from the
    Mohr-Coulomb fit of the peaks, which is the paper's Table 2."""
    f = tmp_path / "m.csv"
    f.write_text("".join(line + "\n" for line in LAB.read_text().splitlines()
                         if not line.startswith("envelope")))
    targets, confs, derived = calibration_targets(f, 0.0)
    assert derived
    assert round(targets["cohesion"], 2) == 11.11
    assert targets["friction_angle"] == pytest.approx(53.17, abs=0.01)
    assert confs == [2.0, 4.0, 6.0]
