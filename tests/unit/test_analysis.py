"""Sensitivity analysis on datasets with known angle and packing effects."""
import numpy as np
import pytest
import xarray as xr
from scipy import stats

from pipeline.analysis.anisotropy import anisotropy_table, variance_decomposition


def test_variance_decomposition_of_an_additive_table():
    """y = a_i + p_j exactly: angle and packing shares are their sums of squares."""
    a = np.array([10.0, 4.0, 1.0, 7.0])
    p = np.array([0.5, -0.5, 0.0])
    y = a[:, None] + p[None, :]
    out = variance_decomposition(y)
    ss_a = 3 * np.sum((a - a.mean()) ** 2)
    ss_p = 4 * np.sum((p - p.mean()) ** 2)
    assert out["angle_share"] == pytest.approx(ss_a / (ss_a + ss_p))
    assert out["packing_share"] == pytest.approx(ss_p / (ss_a + ss_p))
    assert out["residual_share"] == pytest.approx(0.0, abs=1e-12)


def test_a_table_with_as_many_cells_as_parameters_fits_exactly_and_tests_nothing():
    """Two angles, three packings, two cells missing: four cells for the
    additive model's four parameters. Angle 90 has packing 0 alone, so the
    model without angle leaves packing 0's two values 1 and 5 apart (SS 8),
    the one without packing leaves angle 0's row 1, 2, 3 (SS 2)."""
    y = np.array([[1.0, 2.0, 3.0], [5.0, np.nan, np.nan]])
    out = variance_decomposition(y)
    ss_t = np.sum((np.array([1.0, 2.0, 3.0, 5.0]) - 2.75) ** 2)
    assert out["angle_share"] == pytest.approx(8.0 / ss_t)
    assert out["packing_share"] == pytest.approx(2.0 / ss_t)
    assert out["residual_share"] == 0.0
    assert np.isnan(out["p_angle"]) and np.isnan(out["p_packing"])


def test_variance_decomposition_detects_angle_but_not_packing_noise():
    rng = np.random.default_rng(1)
    angle_effect = 20 * np.sin(np.radians(np.arange(0, 91, 15))) ** 2
    y = 50 + angle_effect[:, None] + rng.normal(0, 1.0, (7, 3))
    out = variance_decomposition(y)
    assert out["p_angle"] < 1e-6 and out["p_packing"] > 0.01
    assert out["angle_share"] > 0.95


def test_anisotropy_table_ranks_and_locates_extremes():
    angles = np.arange(0, 91, 15.0)
    u = 60 - 30 * np.sin(np.radians(2 * angles)) ** 2 + 10 * angles / 90   # min near 45
    t = 6.5 + 0.1 * np.cos(np.radians(angles))                            # nearly flat
    packs = np.array([-1.0, 0.0, 1.0]) * 0.5
    ds = xr.Dataset(dict(
        peak_stress=(("angle", "confinement", "packing"), (u[:, None] + packs)[:, None, :]),
        tensile_strength=(("angle", "packing"), t[:, None] + 0.01 * packs)),
        coords=dict(angle=angles, confinement=[0.0], packing=[0, 1, 2]))
    table = anisotropy_table(ds)
    rows = {r["property"]: r for r in table}
    assert rows["ucs"]["angle_of_min"] == 45.0 and rows["ucs"]["angle_of_max"] == 90.0
    assert rows["ucs"]["anisotropy_ratio"] == pytest.approx(u.max() / u.min())
    # the packing offsets are 5 % of the tensile strength's angle effect but
    # under 1 % of the UCS's, so UCS ranks first
    assert [r["property"] for r in table] == ["ucs", "tensile_strength"]
    assert rows["ucs"]["angle_share"] > rows["tensile_strength"]["angle_share"]
    assert rows["tensile_strength"]["relative_range"] < rows["ucs"]["relative_range"]


def test_variance_decomposition_with_a_missing_cell_by_hand():
    """y = a_i + p_j, a = (0, 1, 2), p = (0, 10), cell (2, 1) missing. Without
    packing the best fit leaves 50 + 50 + 0 = 100, without angle 2 + 0.5 = 2.5;
    the additive model fits exactly; the total is 110.8 about the mean 4.8."""
    y = np.array([[0.0, 10.0], [1.0, 11.0], [2.0, np.nan]])
    out = variance_decomposition(y)
    assert out["packing_share"] == pytest.approx(100 / 110.8)
    assert out["angle_share"] == pytest.approx(2.5 / 110.8)
    assert out["residual_share"] == pytest.approx(0.0, abs=1e-12)


def test_variance_decomposition_of_a_full_table_is_the_classical_one():
    rng = np.random.default_rng(3)
    y = rng.normal(0, 1, (5, 3)) + np.arange(5)[:, None]
    grand = y.mean()
    ss_t = np.sum((y - grand) ** 2)
    ss_a = 3 * np.sum((y.mean(1) - grand) ** 2)
    ss_p = 5 * np.sum((y.mean(0) - grand) ** 2)
    out = variance_decomposition(y)
    assert out["angle_share"] == pytest.approx(ss_a / ss_t)
    assert out["packing_share"] == pytest.approx(ss_p / ss_t)
    assert out["residual_share"] == pytest.approx(1 - (ss_a + ss_p) / ss_t)
    f_a = (ss_a / 4) / ((ss_t - ss_a - ss_p) / 8)
    assert out["p_angle"] == pytest.approx(float(stats.f.sf(f_a, 4, 8)))


def test_brazilian_discs_broken_at_a_platen_are_left_out_of_the_tensile_strength():
    angles = np.array([0.0, 45.0, 90.0])
    t = np.array([[6.0, 7.0, 3.0], [7.0, 8.0, 3.5], [8.0, 9.0, 9.5]])
    central = np.array([[4, 6, 0], [3, 5, 0], [2, 7, 9]])
    ds = xr.Dataset(dict(tensile_strength=(("angle", "packing"), t),
                         brazilian_central_cracks=(("angle", "packing"), central)),
                    coords=dict(angle=angles, packing=[0, 1, 2]))
    (row,) = anisotropy_table(ds)
    assert row["tests_used"] == 7 and row["tests"] == 9
    assert row["min"] == pytest.approx(6.5) and row["angle_of_min"] == 0.0
    assert row["max"] == pytest.approx(26.5 / 3) and row["angle_of_max"] == 90.0
