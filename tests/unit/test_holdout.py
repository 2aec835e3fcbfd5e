"""The calibration's held-out check: per-packing quantities, each packing's own
Mohr-Coulomb fit, the held-out means with their standard errors and the
packings a mean needs to resolve the tolerance."""
import math

import numpy as np
import pytest

from pipeline.calibrate import holdout, saved
from pipeline.calibrate.stages import TOLERANCE
from pipeline.spec.points import TESTS, points_at

CONFS = (2.0, 4.0, 6.0)


def sigma1(c, phi_deg, s3):
    """Peak sigma_1 on the Mohr-Coulomb envelope of cohesion c, friction angle phi."""
    s = math.sin(math.radians(phi_deg))
    return 2.0 * c * math.cos(math.radians(phi_deg)) / (1.0 - s) + s3 * (1.0 + s) / (1.0 - s)


def payloads(envelopes, moduli, tensile, failed=()):
    """{point: payloads in packing order} of packings on the given envelopes."""
    def ok(**record):
        return dict(status="ok", record=record)
    out = {}
    for p in points_at(0.0, (0.0,) + CONFS, TESTS):
        runs = []
        for k, (c, phi) in enumerate(envelopes):
            if (p.test, k) in failed:
                runs.append(dict(status="failed", reason="unstable"))
            elif p.test == "brazilian":
                runs.append(ok(tensile_strength_mpa=tensile[k]))
            else:
                runs.append(ok(peak_stress_mpa=sigma1(c, phi, p.confinement_mpa),
                               youngs_modulus_gpa=moduli[k]))
        out[p] = runs
    return out


def test_each_held_out_packing_gets_its_own_envelope_and_the_calibrations_are_left_out():
    envelopes = [(99.0, 10.0), (99.0, 10.0), (11.1, 53.2), (9.5, 50.0), (12.0, 56.0)]
    by_point = payloads(envelopes, [1.0, 1.0, 30.0, 33.0, 36.0], [1.0, 6.0, 6.5, 7.0, 7.5])
    v = holdout.held_values(by_point, first=2, first_brazilian=1)
    assert v["cohesion"] == pytest.approx([11.1, 9.5, 12.0], rel=1e-12)
    assert v["friction_angle"] == pytest.approx([53.2, 50.0, 56.0], rel=1e-12)
    assert v["ucs"] == pytest.approx([sigma1(c, phi, 0.0) for c, phi in envelopes[2:]])
    assert list(v["youngs_modulus"]) == [30.0, 33.0, 36.0]
    # the Brazilian's held-out packings follow its own count
    assert list(v["tensile_strength"]) == [6.0, 6.5, 7.0, 7.5]
    s3, peaks = v["envelope"]
    assert s3 == [0.0, *CONFS] and peaks.shape == (4, 3)


def test_a_failed_run_leaves_its_packing_out_of_that_quantity_only():
    envelopes = [(10.0, 50.0)] * 4
    by_point = payloads(envelopes, [30.0] * 4, [6.0] * 4,
                        failed={("triaxial", 2), ("brazilian", 3)})
    v = holdout.held_values(by_point, first=1, first_brazilian=1)
    assert np.isnan(v["cohesion"][1]) and np.isfinite(v["cohesion"][[0, 2]]).all()
    assert np.isfinite(v["ucs"]).all()
    assert np.isnan(v["tensile_strength"][2])
    rows = {r["quantity"]: r for r in holdout.holdout_table(_result(), v)}
    assert rows["cohesion"]["n"] == 2 and rows["ucs"]["n"] == 3
    assert rows["tensile_strength"]["n"] == 2
    # c and phi of the mean peaks, over the packings whose every peak ran
    assert rows["cohesion"]["mean"] == pytest.approx(10.0, rel=1e-12)
    assert rows["friction_angle"]["mean"] == pytest.approx(50.0, rel=1e-12)


def _result(**lab):
    base = dict(ucs=60.0, youngs_modulus=33.0, cohesion=10.0, friction_angle=50.0,
                tensile_strength=6.0)
    return dict(lab=dict(base, **lab), model=dict(base))


def test_the_held_out_mean_its_standard_error_and_the_verdict_on_it():
    # UCS 10 % high with s.e. 1 %: a miss; E 6 % high with s.e. 1 %: beyond the
    # tolerance by less than 2 s.e.; the Brazilian 4 % high: holds
    ucs = 66.0 + 0.6 * np.array([-1.0, 1.0, -1.0, 1.0]) * math.sqrt(3.0)
    e = 33.0 * 1.06 + 0.33 * np.array([-1.0, 1.0, -1.0, 1.0]) * math.sqrt(3.0)
    values = dict(ucs=ucs, youngs_modulus=e, tensile_strength=np.full(4, 6.24),
                  cohesion=np.full(4, 10.0), friction_angle=np.full(4, 50.0),
                  envelope=([0.0, *CONFS], np.array([[sigma1(10.0, 50.0, s)] * 4
                                                     for s in (0.0, *CONFS)])))
    rows = {r["quantity"]: r for r in holdout.holdout_table(_result(), values)}
    u = rows["ucs"]
    assert u["mean"] == pytest.approx(66.0) and u["n"] == 4
    # sample std 1.2, so the mean's standard error is 0.6 MPa = 1 % of the lab's 60
    assert u["se"] == pytest.approx(0.6) and u["error_pct"] == pytest.approx(10.0)
    assert u["error_se_pct"] == pytest.approx(1.0) and u["status"] == "misses"
    assert rows["youngs_modulus"]["status"] == "unresolved"
    assert rows["tensile_strength"]["status"] == "holds"
    assert rows["tensile_strength"]["se"] == 0.0
    assert rows["cohesion"]["mean"] == pytest.approx(10.0)
    assert u["fitted"] == 60.0 and u["lab"] == 60.0
    text = saved.holdout_misses_text(dict(packings=4, rows=list(rows.values())))
    assert text.startswith("the calibration does not hold on 4 packings it was not fitted on: "
                           "ucs +10.0 +- 1.0 %;")
    assert "youngs_modulus" not in text
    assert saved.holdout_misses_text(dict(packings=4, rows=[rows["tensile_strength"]])) == ""


@pytest.mark.parametrize("cv", [0.03, 0.07, 0.11, 0.27])
def test_the_packings_needed_give_a_mean_a_standard_error_of_half_the_tolerance(cv):
    v = 60.0 * (1.0 + cv * np.array([-1.0, 1.0]) / math.sqrt(2.0))
    values = dict(ucs=v, youngs_modulus=np.full(2, 33.0), tensile_strength=np.full(2, 6.0),
                  cohesion=np.full(2, 10.0), friction_angle=np.full(2, 50.0),
                  envelope=([0.0, 2.0], np.array([[sigma1(10.0, 50.0, s)] * 2
                                                  for s in (0.0, 2.0)])))
    row = holdout.holdout_table(_result(), values)[0]
    assert row["scatter_pct"] == pytest.approx(100.0 * cv)
    n = row["packings_needed"]
    assert cv / math.sqrt(n) <= TOLERANCE / 2.0 < cv / math.sqrt(n - 1)


@pytest.mark.parametrize("n", [0, 1, 101])
def test_a_held_out_count_outside_its_range_is_refused_naming_it(n):
    with pytest.raises(ValueError, match=r"--holdout = .*\[2, 100\]"):
        holdout.check_holdout_packings(n)
