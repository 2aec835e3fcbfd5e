"""Specimens of other than the standard slenderness: a point of their own in
the measurements, the packings and the diagnosis; the calibration and the
envelope fits keep to the standard specimens."""
from pathlib import Path
import zlib

import numpy as np
import pytest

from pipeline.loop.diagnose import measurable, noise_key
from pipeline.loop.noise import residual_sigma
from pipeline.loop.plan_points import candidates
from pipeline.run import experiment
from pipeline.spec.layout import POINT_CODES, POINT_STRIDE, point_seed_offset
from pipeline.spec.measurements import (calibration_targets, derived_envelopes,
                                        load_measurements)
from pipeline.spec.points import SLENDERNESS, Point, TestSpec
from pipeline.spec.study import load_study
from pipeline.workflow.plan_proof import with_rows_of
from pipeline.workflow.synthesize import write_csv

LAB = Path(__file__).parents[2] / "studies" / "quartz_schist" / "lab_0deg.csv"
STUDY = Path(__file__).parents[1] / "pipeline" / "studies" / "diag_tiny.py"
HEADER = "test,angle_deg,confinement_mpa,quantity,value,std,slenderness\n"


def test_short_and_standard_specimens_are_separate_points(tmp_path):
    f = tmp_path / "m.csv"
    f.write_text(HEADER + "ucs,0,0,peak_stress,50,,\nucs,0,0,peak_stress,54,,2\n"
                 "ucs,0,0,peak_stress,80,,1\nucs,0,0,peak_stress,90,,1\n"
                 "brazilian,0,,tensile_strength,6,,\n")
    standard, short, braz = load_measurements(f)
    assert (standard.n, standard.value, standard.slenderness) == (2, 52.0, SLENDERNESS)
    assert (short.n, short.value, short.slenderness) == (2, 85.0, 1.0)
    assert short.point == Point("ucs", 0.0, 0.0, 1.0) != standard.point
    assert standard.point == Point("ucs", 0.0, 0.0) and standard.point.standard
    assert braz.slenderness == SLENDERNESS


@pytest.mark.parametrize("row, needle", [
    ("brazilian,0,,tensile_strength,6,,1", "slenderness applies to the ucs and triaxial"),
    ("envelope,0,,cohesion,10,,1", "an envelope row has no specimen"),
    ("ucs,0,0,peak_stress,50,,4", r"slenderness = 4.0 is outside the allowed range \[0.5, 3\]"),
    ("ucs,0,0,peak_stress,50,,short", "slenderness = 'short' is not a number"),
])
def test_a_bad_slenderness_names_its_line_and_the_range(tmp_path, row, needle):
    f = tmp_path / "m.csv"
    f.write_text(HEADER + "ucs,0,0,peak_stress,50,,\n" + row + "\n")
    with pytest.raises(ValueError, match="m.csv line 3: " + needle):
        load_measurements(f)


def test_calibration_and_envelopes_take_the_standard_specimens_only(tmp_path):
    """Short triaxial specimens beside Table 1 change neither the targets nor
    the Mohr-Coulomb fit of the peaks (Table 2)."""
    rows = [ln for ln in LAB.read_text().splitlines() if not ln.startswith("envelope")]
    plain, shaped = tmp_path / "plain.csv", tmp_path / "shaped.csv"
    plain.write_text("\n".join(rows) + "\n")
    header = next(i for i, ln in enumerate(rows) if ln.startswith("test,"))
    shaped.write_text("\n".join(rows[:header] + [rows[header] + ",slenderness"]
                                + [ln + "," for ln in rows[header + 1:] if ln.strip()]
                                + ["triaxial,0,2,peak_stress,150,,1",
                                   "triaxial,0,6,peak_stress,190,,1",
                                   "ucs,0,0,peak_stress,99,,1"]) + "\n")
    assert calibration_targets(shaped, 0.0) == calibration_targets(plain, 0.0)
    fitted = [m for m in derived_envelopes(load_measurements(shaped))]
    assert [(m.quantity, m.value) for m in fitted] == [
        (m.quantity, m.value) for m in derived_envelopes(load_measurements(plain))]


def test_a_short_specimen_is_half_the_height_and_half_the_discs():
    spec = TestSpec("ucs", 0.0, resolution="tiny", packing=2)
    short = TestSpec("ucs", 0.0, resolution="tiny", packing=2, slenderness=1.0)
    tall, low = (experiment.make_packing(s) for s in (spec, short))
    assert tall.height == 2 * tall.width and low.height == low.width == tall.width
    assert abs(len(low.rad) / len(tall.rad) - 0.5) < 0.05
    assert experiment.packing_key(spec) != experiment.packing_key(short)
    with pytest.raises(ValueError, match="slenderness applies to the ucs and triaxial"):
        TestSpec("brazilian", 0.0, slenderness=1.0).validate()


def test_a_standard_points_packings_stay_and_a_short_one_gets_its_own():
    code = zlib.crc32(b"ucs|30|0") % POINT_CODES
    assert point_seed_offset("ucs", 30, 0) == POINT_STRIDE * (1 + code)
    assert point_seed_offset("ucs", 30, 0, 1.0) != point_seed_offset("ucs", 30, 0)
    study = load_study(STUDY).with_packing_layout("per_point")
    assert study.spec("ucs", 0.0, 0.0, 0, 1.0).seed != study.spec("ucs", 0.0).seed
    assert study.spec("ucs", 0.0, 0.0, 0, 1.0).slenderness == 1.0


def test_synthetic_rows_write_the_column_only_when_a_specimen_is_shaped(tmp_path):
    rows = [("ucs", 0.0, 0.0, "peak_stress", 50.0, 1.5),
            ("brazilian", 0.0, np.nan, "tensile_strength", 6.0, 0.2)]
    plain = write_csv(rows, tmp_path / "plain.csv", "plain")
    assert "slenderness" not in plain.read_text()
    shaped = write_csv(rows + [("ucs", 0.0, 0.0, "peak_stress", 80.0, 2.4, 1.0)],
                       tmp_path / "shaped.csv", "shaped")
    got = load_measurements(shaped)
    assert [(m.test, m.slenderness, m.value) for m in got] == [
        ("ucs", 2.0, 50.0), ("brazilian", 2.0, 6.0), ("ucs", 1.0, 80.0)]


def test_a_measured_short_specimen_leaves_the_standard_one_open():
    points = [dict(test="ucs", angle_deg=0.0, confinement_mpa=0.0, slenderness=1.0,
                   quantity="peak_stress", model=90.0),
              dict(test="ucs", angle_deg=90.0, confinement_mpa=0.0, slenderness=2.0,
                   quantity="peak_stress", model=60.0)]
    tests = candidates(points)
    assert ("ucs", 0.0, 0.0, 2.0) in tests and ("ucs", 0.0, 0.0, 1.0) not in tests
    assert ("ucs", 90.0, 0.0, 2.0) not in tests and ("ucs", 90.0, 0.0, 1.0) in tests


def test_a_point_no_variant_measures_is_left_out_and_named(tmp_path):
    f = tmp_path / "m.csv"
    f.write_text(HEADER + "ucs,0,0,peak_stress,50,,\nucs,0,0,youngs_modulus,20,,1\n"
                 "ucs,30,0,peak_stress,45,,\n")
    rows = load_measurements(f)
    nan = np.nan
    out = {"base": (np.array([50.0, 21.0, 44.0]), np.ones(3), np.full(3, 3), np.ones((3, 3))),
           "knob": (np.array([51.0, nan, 45.0]), np.ones(3), np.full(3, 3), np.ones((3, 3)))}
    kept, rows_kept, lost = measurable(out, rows)
    assert lost == ["ucs (H/W 1) youngs_modulus at 0 deg (line 3)"] and rows_kept == [0, 2]
    assert kept["knob"][0].tolist() == [51.0, 45.0] and kept["base"][3].shape == (2, 3)
    whole = {"base": out["base"]}
    assert measurable(whole, rows) == (whole, [0, 1, 2], [])
    with pytest.raises(ValueError, match="no measured point has a model value"):
        measurable({"base": tuple(a[1:2] for a in out["knob"])}, rows[1:2])


def test_short_specimens_pool_their_scatter_apart_from_the_standard_ones(tmp_path):
    """Two standard UCS points scattering 5 % between packings and two short
    ones scattering 15 %: each shape's sigma is its own scatter, not their mix."""
    f = tmp_path / "m.csv"
    f.write_text(HEADER + "".join(f"ucs,{a},0,peak_stress,100,,{s}\n"
                                  for s in ("", "1") for a in (0, 30)))
    rows = load_measurements(f)
    keys = [noise_key(m) for m in rows]
    assert keys == [("ucs", "peak_stress")] * 2 + [("ucs H/W 1", "peak_stress")] * 2
    packings = 5
    noise = residual_sigma(keys, np.full(4, 100.0), np.array([5.0, 5.0, 15.0, 15.0]),
                           np.full(4, packings), np.full(4, 100.0), np.full(4, np.nan),
                           np.ones(4), np.full(4, np.nan), 0.0)
    assert noise.packing_scatter.tolist() == pytest.approx([5.0, 5.0, 15.0, 15.0])


def test_an_added_short_test_joins_a_design_without_the_column(tmp_path):
    design, added = tmp_path / "design.csv", tmp_path / "added.csv"
    write_csv([("ucs", 0.0, 0.0, "peak_stress", 50.0, 1.5),
               ("brazilian", 0.0, np.nan, "tensile_strength", 6.0, 0.2)], design, "design")
    write_csv([("ucs", 0.0, 0.0, "peak_stress", 80.0, 2.4, 1.0)], added, "added")
    both = with_rows_of(design, added, tmp_path / "both.csv")
    assert both.read_text().startswith("# design\n")
    assert [(m.test, m.slenderness, m.value) for m in load_measurements(both)] == [
        ("ucs", 2.0, 50.0), ("brazilian", 2.0, 6.0), ("ucs", 1.0, 80.0)]
    same = with_rows_of(design, design, tmp_path / "twice.csv")
    assert same.read_text().splitlines()[1:] == (
        design.read_text().splitlines()[1:] + design.read_text().splitlines()[2:])
