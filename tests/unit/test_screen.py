"""Coarse screening's verdict on two diagnoses: whether the ranking held, and
where the two resolutions' models disagree in units of the study's sigma."""
import pytest

from pipeline.loop.screen import DISAGREE_Z, screening
from pipeline.report.diagnosis_text import screening_lines, screening_summary


def _point(angle, model, measured=100.0):
    return dict(test="ucs", angle_deg=angle, confinement_mpa=0.0, quantity="peak_stress",
                model=model, measured=measured)


def _diagnosis(order, verdict, models, sigma=None):
    return dict(ranking=[dict(effect=e) for e in order], verdict=dict(verdict=verdict),
                runs_computed=7, points=[_point(a, m) for a, m in models.items()],
                sigma=sigma)


def test_a_changed_leader_and_a_disagreement_are_reported():
    coarse = _diagnosis(["weak_bedding", "platen_friction", "strength_scatter", "x"],
                        "missing effect: weak_bedding", {0: 110.0, 45: 80.0, 90: 100.0})
    # the study's resolution: sigma 4 MPa at every point
    fine = _diagnosis(["platen_friction", "weak_bedding", "strength_scatter"],
                      "missing effect: platen_friction", {0: 100.0, 45: 81.0, 90: 100.0},
                      sigma=[4.0, 4.0, 4.0])
    s = screening(coarse, fine, "tiny", 3)
    assert not s["top_held"] and not s["order_held"] and not s["verdict_held"]
    d = s["disagreement"]
    assert [p["z"] for p in d["points"]] == pytest.approx([2.5, -0.25, 0.0])
    assert [p["rel"] for p in d["points"]] == pytest.approx([0.1, -1 / 81, 0.0])
    assert d["compared"] == 3 and d["beyond"] == 1 and not d["agree"]
    assert d["rms_z"] == pytest.approx(((2.5 ** 2 + 0.25 ** 2) / 3) ** 0.5)
    text = "\n".join(screening_summary(dict(s, calibration_misfits_pct={"ucs": -42.0})))
    assert "did NOT hold" in text and f"1 of 3 measured points by more than {DISAGREE_Z:g}" \
        in text and "'tiny' calibration missed the lab" in text and "ucs -42.0 %" in text
    report = "\n".join(screening_lines(dict(screening=s)))
    assert report.startswith("## Coarse screening")
    # the worst point first
    assert report.index("+2.5 |") < report.index("-0.2 |")


def test_models_with_no_point_in_common_are_not_said_to_disagree():
    coarse = _diagnosis(["a", "b"], "nothing is missing at this noise level", {0: 100.0})
    fine = _diagnosis(["a", "b"], "nothing is missing at this noise level", {30: 90.0},
                      sigma=[2.0])
    s = screening(coarse, fine, "tiny", 2)
    assert s["disagreement"]["compared"] == 0 and s["disagreement"]["agree"] is None
    text = "\n".join(screening_summary(s))
    assert "no measured point could be compared" in text and "disagree at" not in text


def test_a_held_ranking_on_agreeing_models_says_so_without_warning():
    coarse = _diagnosis(["a", "b", "c"], "nothing is missing at this noise level",
                        {0: 100.0, 30: 90.0})
    fine = _diagnosis(["a", "b"], "nothing is missing at this noise level",
                      {0: 101.0, 30: 90.0, 60: 95.0}, sigma=[2.0, 2.0, 2.0])
    s = screening(coarse, fine, "quick", 2)
    assert s["top_held"] and s["order_held"] and s["verdict_held"]
    assert s["disagreement"]["compared"] == 2 and s["disagreement"]["agree"]
    text = "\n".join(screening_summary(s))
    assert "the ranking held" in text and "WARNING" not in text
