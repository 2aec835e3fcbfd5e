"""Band assignment against the band geometry."""
import numpy as np
import pytest

from dem_core.kernels.neighbors import contact_family, find_pairs
from dem_core.layering import assign_labels, band_normal
from dem_core.material import MICA

W, H = 0.054, 0.108
CENTER = np.array([W / 2, H / 2])
HM, HQ = 0.006, 0.006


def lattice(spacing=0.5e-3, jitter=0.0, seed=0):
    xs = np.arange(spacing / 2, W, spacing)
    ys = np.arange(spacing / 2, H, spacing * np.sqrt(3) / 2)
    pts = np.array([[x + (0.5 * spacing if k % 2 else 0.0), y]
                    for k, y in enumerate(ys) for x in xs])
    pts = pts[pts[:, 0] < W]
    rng = np.random.default_rng(seed)
    return pts + rng.uniform(-jitter, jitter, pts.shape)


def mica_area_fraction(angle, phase, n=1500):
    """Share of the rectangle's area inside mica bands, by fine sampling."""
    g = np.stack(np.meshgrid((np.arange(n) + 0.5) / n * W, (np.arange(2 * n) + 0.5) / (2 * n) * H),
                 -1).reshape(-1, 2)
    return np.mean(assign_labels(g, CENTER, angle, HM, HQ, phase) == MICA)


@pytest.mark.parametrize("angle", [0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0])
def test_mica_share_matches_band_area(angle):
    pts = lattice(jitter=0.1e-3)
    for phase in (0.0, 0.0037, 0.0091):
        share = np.mean(assign_labels(pts, CENTER, angle, HM, HQ, phase) == MICA)
        assert share == pytest.approx(mica_area_fraction(angle, phase), abs=0.01)


@pytest.mark.parametrize("angle", [0.0, 30.0, 45.0, 60.0, 90.0])
def test_contact_family_shares_match_crossing_probability(angle):
    """Over a uniform band phase, a contact of vector d crosses an interface with
    probability 2|d.m|/P, and is mica-mica with probability h_m/P - |d.m|/P."""
    spacing = 0.5e-3
    pts = lattice(spacing)
    pi, pj = find_pairs(pts, np.full(len(pts), 0.5 * spacing), 1e-6)
    proj = np.abs((pts[pj] - pts[pi]) @ band_normal(angle))
    period = HM + HQ
    shares = []
    for phase in np.linspace(0, period, 24, endpoint=False):
        lab = assign_labels(pts, CENTER, angle, HM, HQ, phase)
        fam = np.array([contact_family(a, b) for a, b in zip(lab[pi], lab[pj])])
        shares.append([np.mean(fam == f) for f in range(3)])
    mm, qq, mq = np.mean(shares, axis=0)
    assert mq == pytest.approx(np.mean(2 * proj / period), rel=0.05)
    assert mm == pytest.approx(np.mean(HM / period - proj / period), rel=0.03)
    assert qq == pytest.approx(np.mean(HQ / period - proj / period), rel=0.03)


def test_zero_degree_bands_are_horizontal():
    pts = lattice()                               # rows exactly horizontal
    lab = assign_labels(pts, CENTER, 0.0, HM, HQ, 0.0021)
    for y in np.unique(pts[:, 1]):
        assert len(set(lab[pts[:, 1] == y])) == 1
    column = np.flatnonzero(np.isclose(pts[:, 0], pts[0, 0]))
    changes = np.count_nonzero(np.diff(lab[column[np.argsort(pts[column, 1])]]))
    assert abs(changes - H / HM) <= 1             # one interface every band thickness


def test_ninety_degree_bands_are_vertical():
    pts = lattice()
    lab = assign_labels(pts, CENTER, 90.0, HM, HQ, 0.0021)
    ys = np.unique(pts[:, 1])
    row = pts[:, 1] == ys[0]
    xs = pts[row, 0]
    for x, lb in zip(xs, lab[row]):               # the same label straight up the column
        same_column = np.isclose(pts[:, 0], x)
        assert set(lab[same_column]) == {lb}
