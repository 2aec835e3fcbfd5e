"""The coordinates the loop sizes an effect's parameters in: a secant per
unit of the logarithm for a ratio whose response is multiplicative, and
sizes and standard errors mapped back to values."""
import math

import numpy as np
import pytest

from dem_core.effects import EFFECTS, get
from pipeline.loop.trials import (LOG_SIZED, bounds, coordinate, implied, row_unit,
                                  signatures, trial_settings, value_at)

FOLIATION = get("foliation_stiffness")
ANISOTROPY, SHEAR = FOLIATION.parameters


def test_every_log_sized_parameter_exists_and_is_positive_over_its_range():
    for effect, name in LOG_SIZED:
        p = next(q for q in EFFECTS[effect].parameters if q.name == name)
        assert p.lo > 0 and p.default > 0


def test_a_log_sized_parameter_maps_to_its_logarithm_and_back():
    assert coordinate("foliation_stiffness", SHEAR, 0.2) == pytest.approx(math.log(0.2))
    assert value_at("foliation_stiffness", SHEAR, math.log(0.2)) == pytest.approx(0.2)
    assert bounds("foliation_stiffness", SHEAR) == pytest.approx((math.log(0.05), 0.0))
    # the stiffness ratio's response is near linear in the ratio itself
    assert coordinate("foliation_stiffness", ANISOTROPY, 3.0) == 3.0
    assert bounds("foliation_stiffness", ANISOTROPY) == pytest.approx((-0.8, 4.0))


def test_a_response_linear_in_the_logarithm_is_sized_exactly_from_one_trial():
    """Model = base + a (A - 1) + c ln S: the signatures are a and c whatever
    the trial values, and a change of ln 0.2 in the coordinate is S = 0.2,
    its error the coordinate's times S."""
    a, c = np.array([2.0, -1.0]), np.array([0.5, 3.0])
    base = np.array([10.0, 20.0])
    settings = trial_settings(FOLIATION)
    first = settings[0][1]
    shear = settings[1][1]
    out = {"effect:foliation_stiffness": (base + a * (first["anisotropy_ratio"] - 1.0),),
           "effect:foliation_stiffness:shear_ratio": (
               base + a * (shear["anisotropy_ratio"] - 1.0) + c * math.log(shear["shear_ratio"]),)}
    sig = signatures(out, base, "foliation_stiffness", settings)
    assert sig[:, 0] == pytest.approx(a) and sig[:, 1] == pytest.approx(c)
    value, se = implied("foliation_stiffness", SHEAR, math.log(0.2), 0.1)
    assert value == pytest.approx(0.2) and se == pytest.approx(0.02)
    assert implied("foliation_stiffness", ANISOTROPY, 0.7, 0.1) == pytest.approx((1.7, 0.1))
    # a parameter with no size keeps none
    value, se = implied("foliation_stiffness", SHEAR, math.nan, math.inf)
    assert math.isnan(value) and math.isinf(se)


def test_a_row_unit_is_the_value_where_the_coordinate_is_a_logarithm():
    row = dict(effect="foliation_stiffness", parameters=[
        dict(name="anisotropy_ratio", implied_value=1.7),
        dict(name="shear_ratio", implied_value=0.3)])
    assert row_unit(row, 0) == 1.0 and row_unit(row, 1) == pytest.approx(0.3)
    row["parameters"][1]["implied_value"] = math.nan
    assert row_unit(row, 1) == SHEAR.default
