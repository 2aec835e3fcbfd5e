"""Sensitivity analysis on datasets with known angle and packing effects."""
import numpy as np
import pytest
import xarray as xr

from pipeline.analysis import anisotropy_table, variance_decomposition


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
