"""The diagnosis' sizes as the report and the command line write them."""
import math

from pipeline.calibrate.stages import TOLERANCE
from pipeline.report.diagnosis import held_miss_lines
from pipeline.report.diagnosis_text import scatter_lines, sizes_text, verdict_text
from pipeline.report.improve_text import rerun_text


def weak_bedding_row(strength_ratio):
    return dict(effect="weak_bedding", correlation=[[1.0, 0.1], [0.1, 1.0]], parameters=[
        dict(name="strength_ratio", implied_value=strength_ratio, implied_se=0.03,
             determined=True),
        dict(name="joint_friction", implied_value=0.31, implied_se=0.09, determined=False)])


def test_a_size_the_effect_cannot_take_is_said_to_be_outside_its_range():
    # a linear extrapolation past the off-value: a bedding plane stronger than the rock
    text = sizes_text(weak_bedding_row(1.15))
    assert "strength_ratio = 1.15 +- 0.03 (outside its range 0.05-1)" in text
    assert "joint_friction = 0.31 +- 0.09 (not determined by these data)" in text


def test_a_parameter_left_out_of_the_score_but_pinned_down_is_said_to_be_sized():
    row = weak_bedding_row(0.3)
    row["parameters"][1].update(implied_value=0.68, implied_se=0.085, sized=True)
    text = sizes_text(row)
    assert ("joint_friction = 0.68 +- 0.085 (sized, not scored: it adds nothing "
            "significant beside strength_ratio)") in text
    assert "not determined" not in text


def test_a_size_within_the_range_carries_no_warning():
    assert "outside" not in sizes_text(weak_bedding_row(0.6))
    # beyond the end only in a digit that is not printed
    assert "outside" not in sizes_text(weak_bedding_row(1.0004))


def test_a_candidate_that_cannot_move_the_scatter_gets_no_size_for_it():
    scatter = {"ucs peak_stress": dict(specimen_rel_var=0.01, packing_rel_var=0.004,
                                       measurement_rel_var=0.0009, ratio=2.3,
                                       direction="more", p_value=0.02)}
    ranking = [dict(effect="strength_scatter", parameters=[dict(name="cov")],
                    scatter_value=0.45, scatter_se=0.2),
               dict(effect="platen_friction", parameters=[dict(name="friction")],
                    scatter_value=0.0, scatter_se=math.inf)]
    text = "\n".join(scatter_lines(dict(verdict=dict(p_scatter=0.02, scatter=scatter),
                                        ranking=ranking)))
    assert "strength_scatter cov = 0.45 +- 0.2" in text
    assert "platen_friction" not in text


def test_an_undecided_verdict_names_the_candidate_that_passed_alone():
    verdict = dict(verdict="nothing is missing at this noise level", leading="platen_friction",
                   leading_p=3.8e-5)
    assert verdict_text(verdict) == ("nothing is missing at this noise level; platen_friction "
                                     "is significant on its own (p 3.8e-05): undecided, "
                                     "measure next")
    assert verdict_text(dict(verdict="missing effect: weak_bedding")) == \
        "missing effect: weak_bedding"


def point(test, quantity, measured, model, sigma, source, confinement=math.nan):
    return dict(test=test, angle_deg=0.0, confinement_mpa=confinement, slenderness=2.0,
                quantity=quantity, measured=measured, model=model, source=source,
                rel_error=(model - measured) / measured, z=(model - measured) / sigma)


def test_a_calibration_row_the_model_misses_on_these_packings_is_named_with_its_error():
    """UCS 59.84 MPa in the lab, 70.5 on the diagnosis' packings: +17.8 %, z
    +2.4 at a sigma of 4.44; a row within the tolerance, and a measured row
    however far off, are not the calibration's to name."""
    inside = 102.66 * (1 + 0.9 * TOLERANCE)
    points = [point("ucs", "peak_stress", 59.84, 70.5, 4.44, "calibration"),
              point("triaxial", "peak_stress", 102.66, inside, 5.0, "calibration", 4.0),
              point("ucs", "youngs_modulus", 33.0, 50.0, 1.0, "measurements")]
    text, = held_miss_lines(dict(points=points))
    assert "UCS at 0 deg: peak stress +17.8 % (z +2.4)." in text
    assert f"calibration's {100 * TOLERANCE:g} %" in text
    assert "triaxial at 0 deg" not in text and "youngs" not in text
    assert held_miss_lines(dict(points=points[1:])) == []


def test_the_calibrations_held_out_drift_is_quoted_where_its_rows_miss():
    """With a held-out check recorded, its quantities beyond the tolerance are
    quoted with their standard errors; without one, the check is named."""
    points = [point("ucs", "peak_stress", 59.84, 70.5, 4.44, "calibration")]
    rows = [dict(quantity="ucs", error_pct=8.9, error_se_pct=2.1, status="unresolved"),
            dict(quantity="youngs_modulus", error_pct=-1.9, error_se_pct=1.6, status="holds"),
            dict(quantity="cohesion", error_pct=10.9, error_se_pct=2.7, status="misses")]
    text, = held_miss_lines(dict(points=points, calibration_holdout=dict(packings=8,
                                                                         rows=rows)))
    assert text.endswith("On 8 packings it was not fitted on, the calibrated model itself "
                         "gives ucs +8.9 +- 2.1 % (unresolved), cohesion +10.9 +- 2.7 % "
                         "(misses) against the lab (`calibrate --holdout 8`).")
    text, = held_miss_lines(dict(points=points))
    assert text.endswith("`calibrate --holdout 8` measures how far the calibrated model moves "
                         "on packings it was not fitted on.")


def test_the_re_run_fit_confirmed_on_other_packings_is_said_with_its_own_test():
    left = dict(misfit=4.2, dof=5, p_value=0.52, within_noise=True)
    res = dict(lack_of_fit_after=left, confirmation=None)
    assert rerun_text(res).endswith("p = 0.52: within the noise: the effect explains the misfit")
    res["confirmation"] = dict(misfit=19.4, dof=5, p_value=0.0016, within_noise=False, seed=7000)
    text = rerun_text(res)
    assert "packings none of its runs had (seed 7000)" in text
    assert text.endswith("misfit 19.4, p = 0.0016, structure remains there")
