"""Properties against the paper's tables and closed forms."""
import math

import numpy as np
import pytest

from pipeline.run.properties import (CI_SHARE, brazilian_strength, crack_damage_stress,
                                     crack_initiation_stress, poisson_ratio, tangent_modulus)
from pipeline.spec.envelope import mohr_coulomb

# the paper's Table 1 (sigma_3, peak sigma_1 in MPa) and Table 2 (c, phi)
TABLE1 = [(0.0, 59.84), (2.0, 95.23), (4.0, 102.66), (6.0, 117.51)]


def test_mohr_coulomb_fit_reproduces_table2_from_table1():
    s3, s1 = zip(*TABLE1)
    c, phi, _, _ = mohr_coulomb(s3, s1)
    assert round(c, 2) == 11.11
    assert round(phi, 2) == pytest.approx(53.17, abs=0.01)


def test_mohr_coulomb_recovers_an_exact_envelope():
    c, phi = 20.0, 35.0
    sp = math.sin(math.radians(phi))
    s3 = np.array([0.0, 5.0, 10.0])
    s1 = s3 * (1 + sp) / (1 - sp) + 2 * c * math.cos(math.radians(phi)) / (1 - sp)
    got_c, got_phi, _, _ = mohr_coulomb(s3, s1)
    assert got_c == pytest.approx(c, rel=1e-12) and got_phi == pytest.approx(phi, rel=1e-12)


def test_brazilian_formula():
    # the paper's 6.65 MPa on a 54 mm disc needs F = sigma pi D / 2 per metre
    f = 6.65e6 * math.pi * 0.054 / 2
    assert brazilian_strength(f, 0.054) == pytest.approx(6.65e6, rel=1e-12)


def test_tangent_modulus_and_poisson_of_a_bilinear_curve():
    """Linear to 80 % of peak at E = 30 GPa, nu = 0.25, then softer: E_t50 and nu
    come from the linear part only."""
    e = np.linspace(0, 4e-3, 401)
    s = np.where(e < 2e-3, 30e9 * e, 60e6 + 5e9 * (e - 2e-3))
    s = np.where(e > 3e-3, 65e6 - 40e9 * (e - 3e-3), s)
    # the platens see the platen contacts' compliance too: twice the strain
    hist = dict(axial_strain=2 * e, axial_stress=s, lateral_strain=-0.6 * e,
                gauge_axial_strain=e, gauge_lateral_strain=-0.25 * e)
    assert tangent_modulus(hist) == pytest.approx(30e9, rel=1e-9)
    assert poisson_ratio(hist) == pytest.approx(0.25, rel=1e-9)
    assert tangent_modulus(hist, strain="axial_strain") == pytest.approx(15e9, rel=1e-9)
    assert poisson_ratio(hist, lateral="lateral_strain",
                         axial="axial_strain") == pytest.approx(0.3, rel=1e-9)


def test_crack_thresholds_of_a_synthetic_test():
    """Cracks from the 40th record on, growing fast towards the peak: sigma_ci
    is the stress by which CI_SHARE of the cracks at the peak have formed. The
    area strain eps_a + eps_l peaks (then dilates) at the 80th record: sigma_cd."""
    n, k_peak = 101, 100
    stress = np.linspace(0.0, 100e6, n)
    axial = np.linspace(0.0, 4e-3, n)
    cracks = np.where(np.arange(n) >= 40, (np.arange(n) - 39.0) ** 3, 0.0)
    cracks[:40] = 0.0
    # lateral: -0.25 eps_a up to record 80, then growing dilation
    lateral = -0.25 * axial - np.where(np.arange(n) > 80, 4.0 * (axial - axial[80]), 0.0)
    hist = dict(axial_stress=stress, cracks=cracks, gauge_axial_strain=axial,
                gauge_lateral_strain=lateral)
    first = int(np.argmax(cracks >= CI_SHARE * cracks[k_peak]))
    assert first > 40 and crack_initiation_stress(hist) == stress[first]
    assert crack_damage_stress(hist) == stress[80]
    assert math.isnan(crack_initiation_stress(dict(hist, cracks=np.zeros(n))))
