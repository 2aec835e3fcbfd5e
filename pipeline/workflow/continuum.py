"""Measurements from published continuum theory, not from the engine: data on
which the diagnosis loop meets physics it did not make, each set with the
verdict a rock mechanician would expect of it.

- Jaeger's single plane of weakness (Jaeger J C, 1960, Shear failure of
  anisotropic rocks, Geological Magazine 97:65-72): an isotropic matrix and
  one weak plane with its own cohesion c_w and friction angle phi_w. With beta
  the angle between sigma_1 and the plane's normal (the layering angle in this
  project's convention: 0 deg, layers across the load), the plane slips when
  sigma_1 - sigma_3 = 2 (c_w + sigma_3 tan phi_w) / ((1 - tan phi_w cot beta)
  sin 2 beta); the rock fails at the lower of that and the matrix strength.
  Expected: a weak bedding plane. A second set adds biaxial tests where the
  plane slides, at higher confinement: expected, the plane's friction sized.
- A transversely isotropic elastic solid (Lekhnitskii S G, 1963, Theory of
  elasticity of an anisotropic elastic body, Holden-Day): loaded at beta to
  the symmetry axis (the foliation normal), 1 / E(beta) = cos^4 beta / E_n
  + sin^4 beta / E_p + (1 / G - 2 nu / E_n) sin^2 beta cos^2 beta, with a shear
  modulus G on the foliation below Saint-Venant's estimate. Expected: a
  foliation stiffness.
- McLamore and Gray's continuous variation (McLamore R, Gray K E, 1967, The
  mechanical behavior of anisotropic sedimentary rocks, J Eng Ind 89:62-73):
  not one plane but a Mohr-Coulomb rock whose cohesion and friction vary
  smoothly with the orientation, c(beta) = c_0 - B cos^n 2(beta - beta_min)
  and tan phi(beta) = tan phi_0 - D cos^n 2(beta - beta_min), so that the
  strength dips to a rounded minimum at beta_min instead of Jaeger's cusp.
  Expected: a weak bedding plane.
"""
import math

from pipeline.spec.envelope import mohr_coulomb
from pipeline.workflow.synthesize import noisy, write_csv

ANGLES = (0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0)
TRIAXIAL_ANGLES = (0.0, 30.0, 60.0, 90.0)
# biaxial tests where Jaeger's plane slides (beta between phi_w and 90 deg) at
# confinements beyond the set's: the plane's friction acts in proportion to the
# normal stress on it, so these are what size it; three specimens each
SLIDING_POINTS = tuple(("triaxial", a, c, "peak_stress") for c in (8.0, 12.0)
                       for a in (45.0, 60.0))
SLIDING_SPECIMENS = 3
# the strength sets' design: UCS at every angle, 4 MPa biaxial tests at four
STRENGTH_POINTS = ([("ucs", a, 0.0, "peak_stress") for a in ANGLES]
                   + [("triaxial", a, 4.0, "peak_stress") for a in TRIAXIAL_ANGLES])


def jaeger_strength(angle_deg, sigma3, matrix_sigma1, cw, phiw_deg):
    """sigma_1 at failure [MPa] of a matrix whose strength at ``sigma3`` is
    ``matrix_sigma1``, crossed by one plane of cohesion ``cw`` [MPa] and friction
    angle ``phiw_deg`` whose normal is ``angle_deg`` from sigma_1."""
    beta = math.radians(angle_deg)
    mu = math.tan(math.radians(phiw_deg))
    sin2b = math.sin(2.0 * beta)
    # no slip with the plane across or along the load, or where the plane's
    # friction alone holds it (1 - mu cot beta <= 0)
    if sin2b <= 1e-12 or 1.0 - mu / math.tan(beta) <= 0.0:
        return matrix_sigma1
    plane = sigma3 + 2.0 * (cw + sigma3 * mu) / ((1.0 - mu / math.tan(beta)) * sin2b)
    return min(matrix_sigma1, plane)


def mohr_coulomb_strength(sigma3, cohesion, phi_deg):
    """sigma_1 at failure [MPa] of a Mohr-Coulomb solid."""
    sin = math.sin(math.radians(phi_deg))
    return (sigma3 * (1.0 + sin) + 2.0 * cohesion * math.cos(math.radians(phi_deg))) \
        / (1.0 - sin)


def mclamore_gray_strength(angle_deg, sigma3, c0, phi0_deg, c_drop, tan_drop, beta_min_deg,
                           n=6):
    """sigma_1 at failure [MPa] with cohesion c0 - c_drop w and friction
    tan phi0 - tan_drop w, w = cos^n 2(beta - beta_min) (``n`` even: one dip)."""
    w = math.cos(math.radians(2.0 * (angle_deg - beta_min_deg))) ** n
    phi = math.degrees(math.atan(math.tan(math.radians(phi0_deg)) - tan_drop * w))
    return mohr_coulomb_strength(sigma3, c0 - c_drop * w, phi)


def ti_modulus(angle_deg, e_normal, e_parallel, shear, nu):
    """Young's modulus [GPa] of a transversely isotropic solid loaded at
    ``angle_deg`` to its symmetry axis: moduli across (``e_normal``) and along
    (``e_parallel``) the foliation, shear modulus ``shear`` on it and Poisson's
    ratio ``nu`` of a strain along the foliation under a load across it."""
    c2 = math.cos(math.radians(angle_deg)) ** 2
    s2 = 1.0 - c2
    return 1.0 / (c2 * c2 / e_normal + s2 * s2 / e_parallel
                  + (1.0 / shear - 2.0 * nu / e_normal) * s2 * c2)


def saint_venant_shear(e_normal, e_parallel, nu):
    """Saint-Venant's estimate of the shear modulus on the foliation [GPa]."""
    return 1.0 / (1.0 / e_normal + 1.0 / e_parallel + 2.0 * nu / e_normal)


def jaeger_value(matrix, cw, phiw_deg):
    """value(test, angle, confinement, quantity) of Jaeger's rock: a peak
    stress [MPa] in UCS and biaxial tests, None for anything else; the matrix
    between and beyond the confinements of ``matrix`` on its Mohr-Coulomb
    envelope."""
    c_ref, phi_ref = matrix_envelope(matrix)

    def strength(angle, conf):
        m = matrix[conf] if conf in matrix else mohr_coulomb_strength(conf, c_ref, phi_ref)
        return jaeger_strength(angle, conf, m, cw, phiw_deg)
    return peak_stress_value(strength)


def peak_stress_value(strength):
    """value(test, angle, confinement, quantity) of a strength theory
    ``strength(angle, confinement)`` [MPa]: the peak stress of UCS and biaxial
    tests, None for anything else (the theory says nothing there)."""
    def value(test, angle, conf, quantity):
        if quantity != "peak_stress" or test not in ("ucs", "triaxial"):
            return None
        return strength(angle, conf)
    return value


def rows_of(value, points):
    """(test, angle, confinement, quantity, value) at ``points``."""
    return [(t, a, c, q, value(t, a, c, q)) for t, a, c, q in points]


def matrix_envelope(matrix):
    """(cohesion [MPa], friction angle [deg]) of the Mohr-Coulomb envelope
    through the matrix's UCS and 4 MPa strength ({0.0: ..., 4.0: ...})."""
    return mohr_coulomb([0.0, 4.0], [matrix[0.0], matrix[4.0]])[:2]


def mclamore_gray_value(matrix, c_ratio, phi_min_deg, beta_min_deg, n=6):
    """value(test, angle, confinement, quantity) under McLamore and Gray's
    variation, its constants chosen so that the envelope at 0 deg passes
    through ``matrix`` and, at ``beta_min_deg``, the cohesion is ``c_ratio`` of
    that envelope's and the friction angle ``phi_min_deg``: a peak stress [MPa]
    in UCS and biaxial tests, None for anything else."""
    c_ref, phi_ref = matrix_envelope(matrix)
    tan_ref = math.tan(math.radians(phi_ref))
    # the weight at 0 deg, which the constants absorb
    w0 = math.cos(math.radians(2.0 * beta_min_deg)) ** n
    c_drop = c_ref * (1.0 - c_ratio) / (1.0 - w0)
    tan_drop = (tan_ref - math.tan(math.radians(phi_min_deg))) / (1.0 - w0)
    c0, phi0 = c_ref + c_drop * w0, math.degrees(math.atan(tan_ref + tan_drop * w0))

    return peak_stress_value(lambda angle, conf: mclamore_gray_strength(
        angle, conf, c0, phi0, c_drop, tan_drop, beta_min_deg, n))


def ti_value(e_normal, e_parallel, shear, nu):
    """value(test, angle, confinement, quantity) of the transversely isotropic
    solid: a UCS test's Young's modulus [GPa], None for anything else."""
    def value(test, angle, conf, quantity):
        if (test, quantity) != ("ucs", "youngs_modulus"):
            return None
        return ti_modulus(angle, e_normal, e_parallel, shear, nu)
    return value


def continuum_sets(lab, noise=0.03, seed=0):
    """The sets, built around the lab's own 0 deg values ``lab`` ({(test,
    confinement, quantity): value}, e.g. from the calibration's measurements
    file): [{name, expected, theory, rows}]."""
    matrix = {0.0: lab[("ucs", 0.0, "peak_stress")], 4.0: lab[("triaxial", 4.0, "peak_stress")]}
    e_n = lab[("ucs", 0.0, "youngs_modulus")]
    e_p, nu = 2.0 * e_n, 0.25
    shear = 0.6 * saint_venant_shear(e_n, e_p, nu)
    cw, phiw = 9.0, 30.0
    mg_c_ratio, mg_phi_min, mg_beta_min = 0.7, 30.0, 60.0
    c_ref, phi_ref = matrix_envelope(matrix)
    jaeger = jaeger_value(matrix, cw, phiw)
    jaeger_rows = noisy(rows_of(jaeger, STRENGTH_POINTS), noise, seed)
    ti = ti_value(e_n, e_p, shear, nu)
    mg = mclamore_gray_value(matrix, mg_c_ratio, mg_phi_min, mg_beta_min)
    return [
        dict(name="jaeger_plane_of_weakness", expected="weak_bedding",
             theory=(f"Jaeger's single plane of weakness: the lab's 0 deg strength as an "
                     f"isotropic matrix ({matrix[0.0]:g} MPa in UCS, {matrix[4.0]:g} MPa at "
                     f"4 MPa), a plane with c_w = {cw:g} MPa, phi_w = {phiw:g} deg"),
             rows=jaeger_rows, value=jaeger),
        dict(name="jaeger_confined_sliding", expected="weak_bedding",
             theory=(f"Jaeger's set (the same rows and noise) and biaxial peaks at 45 and "
                     f"60 deg at 8 and 12 MPa, {SLIDING_SPECIMENS} specimens each (their noise "
                     f"seed {seed + 3})"),
             rows=jaeger_rows + noisy(
                 [r for r in rows_of(jaeger, SLIDING_POINTS) for _ in range(SLIDING_SPECIMENS)],
                 noise, seed + 3), value=jaeger),
        dict(name="transversely_isotropic", expected="foliation_stiffness",
             theory=(f"transversely isotropic elasticity: E across the foliation {e_n:g} GPa "
                     f"(the lab's), along it {e_p:g} GPa, nu {nu:g}, shear modulus on it "
                     f"{shear:.3g} GPa (0.6 x Saint-Venant's)"),
             rows=noisy(rows_of(ti, [("ucs", a, 0.0, "youngs_modulus") for a in ANGLES]),
                        noise, seed + 1), value=ti),
        dict(name="mclamore_gray_variation", expected="weak_bedding",
             theory=("McLamore and Gray's continuous variation: the lab's 0 deg envelope "
                     f"(c = {c_ref:.3g} MPa, phi = {phi_ref:.3g} deg), cohesion down to "
                     f"{mg_c_ratio:g} of it and phi to {mg_phi_min:g} deg at "
                     f"{mg_beta_min:g} deg, exponent 6"),
             rows=noisy(rows_of(mg, STRENGTH_POINTS), noise, seed + 2), value=mg),
    ]


def measured_again(s, test, angle, conf, quantities, specimens, noise, seed):
    """``specimens`` rows per quantity at one point, each a specimen with its
    own noise, as the set's theory makes them; [] where it says nothing
    there."""
    rows = [(test, angle, conf, q, v) for q in quantities
            for v in [s["value"](test, angle, conf, q)] if v is not None]
    return noisy([r for r in rows for _ in range(specimens)], noise, seed)


def write_set(s, folder, noise, seed):
    """The set's measurements CSV in ``folder``; returns its path."""
    note = (f"{s['theory']}; relative noise {noise:g}, seed {seed}; expected verdict: "
            f"missing effect {s['expected']} (not made by the engine)")
    return write_csv(s["rows"], folder / f"{s['name']}.csv", note)
