"""The continuum-theory measurement sets against the theories' own closed
forms: Jaeger's weakest orientation and strength, the transversely isotropic
modulus in its isotropic and Saint-Venant limits, McLamore and Gray's
strength at its minimum and away from it."""
import math

import numpy as np
import pytest

from pipeline.workflow.continuum import (ANGLES, SLIDING_POINTS, STRENGTH_POINTS,
                                         TRIAXIAL_ANGLES, continuum_sets, jaeger_strength,
                                         mclamore_gray_strength, mclamore_gray_value,
                                         measured_again, mohr_coulomb_strength, rows_of,
                                         saint_venant_shear, ti_modulus)
from pipeline.spec.envelope import mohr_coulomb

from helpers import benchmark_module

LAB = {("ucs", 0.0, "peak_stress"): 59.84, ("triaxial", 4.0, "peak_stress"): 102.66,
       ("ucs", 0.0, "youngs_modulus"): 33.0}


@pytest.mark.parametrize("sigma3,phiw", [(0.0, 30.0), (4.0, 30.0), (10.0, 20.0)])
def test_the_plane_is_weakest_at_45_plus_half_its_friction_angle(sigma3, phiw):
    """Jaeger: the minimum of the slip strength lies at beta = 45 + phi_w / 2,
    where sigma_1 - sigma_3 = 2 (c_w + mu sigma_3) / (sqrt(1 + mu^2) - mu)."""
    cw, mu = 5.0, math.tan(math.radians(phiw))
    betas = np.linspace(0.0, 90.0, 90_001)
    s1 = np.array([jaeger_strength(b, sigma3, 1e9, cw, phiw) for b in betas])
    assert betas[np.argmin(s1)] == pytest.approx(45.0 + phiw / 2, abs=2e-3)
    expected = sigma3 + 2 * (cw + mu * sigma3) / (math.sqrt(1 + mu * mu) - mu)
    assert s1.min() == pytest.approx(expected, rel=1e-9)


def test_the_plane_cannot_slip_across_along_or_within_its_friction_angle():
    for beta in (0.0, 10.0, 30.0, 90.0):        # phi_w = 30 deg
        assert jaeger_strength(beta, 2.0, 80.0, 1.0, 30.0) == 80.0
    assert jaeger_strength(60.0, 2.0, 80.0, 1.0, 30.0) < 80.0


def test_an_isotropic_solid_has_one_modulus_at_every_angle():
    e, nu = 40.0, 0.2
    for beta in ANGLES:
        assert ti_modulus(beta, e, e, e / (2 * (1 + nu)), nu) == pytest.approx(e, rel=1e-12)


def test_saint_venants_shear_modulus_interpolates_the_compliance():
    """With Saint-Venant's G, 1 / E(beta) = cos^2 / E_n + sin^2 / E_p exactly; a
    softer G makes intermediate angles softer than both."""
    e_n, e_p, nu = 30.0, 60.0, 0.25
    g = saint_venant_shear(e_n, e_p, nu)
    for beta in ANGLES:
        c2 = math.cos(math.radians(beta)) ** 2
        assert 1 / ti_modulus(beta, e_n, e_p, g, nu) == pytest.approx(c2 / e_n + (1 - c2) / e_p,
                                                                      rel=1e-12)
    assert ti_modulus(0.0, e_n, e_p, g, nu) == pytest.approx(e_n)
    assert ti_modulus(90.0, e_n, e_p, g, nu) == pytest.approx(e_p)
    assert ti_modulus(30.0, e_n, e_p, 0.5 * g, nu) < e_n


def test_the_sets_are_the_lab_at_zero_degrees_and_repeat_with_their_seed():
    sets = continuum_sets(LAB, noise=0.0)
    jaeger, _, ti, mg = sets
    assert [s["expected"] for s in sets] == ["weak_bedding", "weak_bedding",
                                             "foliation_stiffness", "weak_bedding"]
    assert len(jaeger["rows"]) == len(mg["rows"]) == len(ANGLES) + len(TRIAXIAL_ANGLES)
    for rows in (jaeger["rows"] + ti["rows"], mg["rows"] + ti["rows"]):
        first = {(t, c, q): v for t, a, c, q, v, _ in rows if a == 0.0}
        assert first == pytest.approx(LAB, rel=1e-12)
    noisy = [continuum_sets(LAB, noise=0.03, seed=4) for _ in range(2)]
    assert noisy[0][0]["rows"] == noisy[1][0]["rows"]
    for clean_row, row in zip(jaeger["rows"], noisy[0][0]["rows"]):
        clean, (value, std) = clean_row[4], row[4:]
        assert std == pytest.approx(0.03 * clean)
        assert abs(value / clean - 1) < 0.15


def test_the_confined_set_is_jaegers_and_tests_where_the_plane_slides():
    """The same rows and noise as Jaeger's set, and three specimens of each
    biaxial test at 45 and 60 deg at 8 and 12 MPa. At 60 deg and 8 MPa the
    plane (c_w 9 MPa, phi_w 30 deg) slips at sigma_1 = 8 + 2 (9 + 8 tan 30)
    / ((1 - tan 30 cot 60) sin 120) = 55.18 MPa, far below the matrix."""
    for noise in (0.0, 0.03):
        jaeger, confined = continuum_sets(LAB, noise=noise, seed=2)[:2]
        n = len(jaeger["rows"])
        assert confined["rows"][:n] == jaeger["rows"]
        extra = confined["rows"][n:]
        assert [r[:4] for r in extra] == [p for p in SLIDING_POINTS for _ in range(3)]
    clean = {r[:3]: r[4] for r in continuum_sets(LAB, noise=0.0)[1]["rows"][n:]}
    tan = math.tan(math.radians(30.0))
    slip = 8.0 + 2 * (9.0 + 8.0 * tan) / ((1 - tan / math.tan(math.radians(60.0)))
                                          * math.sin(math.radians(120.0)))
    assert slip == pytest.approx(55.18, abs=0.01)
    assert clean[("triaxial", 60.0, 8.0)] == pytest.approx(slip, rel=1e-12)
    assert len({r[4] for r in extra}) == len(extra)


def test_the_mohr_coulomb_envelope_through_two_strengths_gives_them_back():
    """c = 10 MPa, phi = 50 deg: UCS = 2 c cos phi / (1 - sin phi) = 54.95 MPa."""
    assert mohr_coulomb_strength(0.0, 10.0, 50.0) == pytest.approx(
        2 * 10 * math.cos(math.radians(50)) / (1 - math.sin(math.radians(50))), rel=1e-12)
    c, phi = mohr_coulomb([0.0, 4.0], [LAB[("ucs", 0.0, "peak_stress")],
                                       LAB[("triaxial", 4.0, "peak_stress")]])[:2]
    assert mohr_coulomb_strength(0.0, c, phi) == pytest.approx(59.84, rel=1e-12)
    assert mohr_coulomb_strength(4.0, c, phi) == pytest.approx(102.66, rel=1e-12)


def test_mclamore_gray_dips_to_its_minimum_and_is_the_matrix_away_from_it():
    """At beta_min the weakness has the minimum's c and phi exactly; with the
    exponent 6 the weight has fallen to cos^6(60 deg) = 1/64 at 30 deg from it."""
    s1 = [mclamore_gray_strength(b, 4.0, 10.0, 50.0, 4.0, 0.5, 60.0) for b in range(91)]
    assert int(np.argmin(s1)) == 60
    tan_min = math.tan(math.radians(50.0)) - 0.5
    assert s1[60] == pytest.approx(mohr_coulomb_strength(
        4.0, 6.0, math.degrees(math.atan(tan_min))), rel=1e-12)
    w = 0.5 ** 6
    assert s1[90] == pytest.approx(mohr_coulomb_strength(
        4.0, 10.0 - 4.0 * w, math.degrees(math.atan(math.tan(math.radians(50.0)) - 0.5 * w))),
        rel=1e-12)
    # the set's constants put its minimum where it was asked to be
    matrix = {0.0: 59.84, 4.0: 102.66}
    value = mclamore_gray_value(matrix, 0.7, 30.0, 60.0)
    rows = {(a, c): v for _, a, c, _, v in rows_of(value, STRENGTH_POINTS)}
    c_ref = mohr_coulomb([0.0, 4.0], [59.84, 102.66])[0]
    assert rows[(60.0, 0.0)] == pytest.approx(mohr_coulomb_strength(0.0, 0.7 * c_ref, 30.0),
                                              rel=1e-12)
    assert rows[(90.0, 4.0)] == pytest.approx(102.66, rel=1e-12)


def test_a_set_measures_again_where_its_theory_has_a_value():
    """More specimens at a point come from the set's own theory: at 8 MPa the
    Jaeger matrix is on the envelope through its 0 and 4 MPa strengths (no
    slip across the layers); the TI set has a modulus only; each row a
    specimen with its own noise."""
    jaeger, _, ti, _ = continuum_sets(LAB, noise=0.0)
    c, phi = mohr_coulomb([0.0, 4.0], [59.84, 102.66])[:2]
    assert jaeger["value"]("triaxial", 0.0, 8.0, "peak_stress") == pytest.approx(
        mohr_coulomb_strength(8.0, c, phi), rel=1e-12)
    assert jaeger["value"]("ucs", 0.0, 0.0, "youngs_modulus") is None
    rows = measured_again(ti, "ucs", 45.0, 0.0, ["youngs_modulus", "peak_stress"], 3, 0.0, 1)
    assert [r[:4] for r in rows] == [("ucs", 45.0, 0.0, "youngs_modulus")] * 3
    assert all(r[4] == pytest.approx(ti["value"]("ucs", 45.0, 0.0, "youngs_modulus"))
               for r in rows)
    drawn = [r[4] for r in measured_again(ti, "ucs", 45.0, 0.0, ["youngs_modulus"], 3, 0.03, 1)]
    assert len(set(drawn)) == 3
    assert measured_again(ti, "brazilian", 0.0, math.nan, ["tensile_strength"], 3, 0.03, 1) == []


def test_a_transversely_isotropic_curve_has_the_form_the_reach_map_measures_against():
    """Every transversely isotropic solid's 1 / E(beta) is a0 + a2 cos 2b +
    a4 cos 4b, so the reach benchmark's miss is nil on one (a soft foliation
    shear, as in the continuum set); a term in cos 6b, which no such solid
    has, is missed at the five angles by what least squares leaves of it."""
    ti_form_miss = benchmark_module("foliation_stiffness_reach").ti_form_miss
    angles = np.array([0.0, 30.0, 45.0, 60.0, 90.0])
    g = 0.6 * saint_venant_shear(33.0, 66.0, 0.25)
    solid = [ti_modulus(a, 33.0, 66.0, g, 0.25) for a in angles]
    assert ti_form_miss(angles, solid) < 1e-12
    b = np.radians(angles)
    x = np.column_stack([np.ones(5), np.cos(2 * b), np.cos(4 * b)])
    extra = 0.1 * np.cos(6 * b)
    left = extra - x @ np.linalg.lstsq(x, extra, rcond=None)[0]
    assert ti_form_miss(angles, 1.0 / (1.0 + extra)) == pytest.approx(
        np.max(np.abs(left / (1.0 + extra - left))), rel=1e-9)


def _loading(e_elastic, e_cracking, knee, peak):
    """A UCS history: stress rising at ``e_elastic`` [Pa] to ``knee`` [Pa], then
    at ``e_cracking`` to ``peak`` [Pa] and falling after it, with one crack per
    record from the knee on."""
    strain = np.linspace(0.0, 4e-3, 401)
    at_knee = knee / e_elastic
    stress = np.where(strain <= at_knee, e_elastic * strain,
                      knee + e_cracking * (strain - at_knee))
    top = int(np.argmax(stress >= peak))
    stress[top:] = peak - e_elastic * (strain[top:] - strain[top])
    cracks = 5 + np.cumsum(strain > at_knee)
    return {"axial_stress": stress, "gauge_axial_strain": strain, "axial_strain": strain,
            "cracks": cracks}


def test_the_reach_map_separates_the_elastic_modulus_from_the_reported_one():
    """Cracking from 35 % of the peak on lowers E_t50 (40-60 %) to the cracked
    slope; the elastic modulus (10-30 %) keeps the initial one, and the cracks
    counted by half the peak are those since the knee, not the 5 before loading."""
    from pipeline.run.properties import tangent_modulus
    reach = benchmark_module("foliation_stiffness_reach")
    h = _loading(40e9, 25e9, 35e6, 100e6)
    assert reach.elastic_modulus(h) == pytest.approx(40e9, rel=1e-9)
    assert tangent_modulus(h) == pytest.approx(25e9, rel=1e-9)
    half = int(np.argmax(h["axial_stress"] >= 50e6))
    assert reach.cracks_by_half_peak(h) == half - int(np.argmax(h["axial_stress"] > 35e6)) + 1
    coarse = {k: v[::100] for k, v in h.items()}     # at most one record per window
    assert math.isnan(reach.elastic_modulus(coarse)) and math.isnan(tangent_modulus(coarse))
