"""The band boundary as an interface of its own: a contact across it is the
half of each disc in series with the interface's compliance per unit area, and
a column of bands is a laminate."""
import math

import numpy as np
import pytest

from dem_core.material import FamilyParams, InterfaceParams, Material
from helpers import GPa, MPa, UNBREAKABLE, bonded_cluster

R = 0.5e-3
E_MICA, E_QUARTZ = 10 * GPa, 40 * GPa
KRATIO_MICA, KRATIO_QUARTZ = 3.0, 2.0
KN_I, KS_I = 2e13, 8e12          # about as compliant as half a mica disc
BONDS = dict(friction_angle_deg=30.0, friction=0.5, bonded_fraction=1.0, **UNBREAKABLE)


def _material(**kw):
    return Material(FamilyParams(emod=E_MICA, kratio=KRATIO_MICA, **BONDS),
                    FamilyParams(emod=E_QUARTZ, kratio=KRATIO_QUARTZ, **BONDS),
                    InterfaceParams(kn=KN_I, ks=KS_I, **BONDS), **kw)


def test_a_contact_across_the_interface_is_two_half_discs_and_the_interface_in_series():
    r_m, r_q = 0.4e-3, 0.6e-3
    sim = bonded_cluster([[0.0, 0.0], [r_m + r_q, 0.0]], [r_m, r_q], _material(), label=[0, 1])
    assert sim.fj.family[0] == 2
    assert sim.fj.kn[0] == pytest.approx(1 / (r_m / E_MICA + r_q / E_QUARTZ + 1 / KN_I),
                                         rel=1e-12)
    assert sim.fj.ks[0] == pytest.approx(
        1 / (r_m * KRATIO_MICA / E_MICA + r_q * KRATIO_QUARTZ / E_QUARTZ + 1 / KS_I), rel=1e-12)
    # within a mineral the same law is PFC's k_n = E* / (R1 + R2)
    mica = bonded_cluster([[0.0, 0.0], [2 * R, 0.0]], [R, R], _material(), label=[0, 0])
    assert mica.fj.kn[0] == pytest.approx(E_MICA / (2 * R), rel=1e-12)
    assert mica.fj.ks[0] == pytest.approx(E_MICA / (2 * R) / KRATIO_MICA, rel=1e-12)


def test_a_welded_interface_adds_no_compliance():
    welded = Material(FamilyParams(emod=E_MICA, kratio=KRATIO_MICA, **BONDS),
                      FamilyParams(emod=E_QUARTZ, kratio=KRATIO_QUARTZ, **BONDS),
                      InterfaceParams(kn=math.inf, ks=math.inf, **BONDS))
    sim = bonded_cluster([[0.0, 0.0], [2 * R, 0.0]], [R, R], welded, label=[0, 1])
    assert sim.fj.kn[0] == pytest.approx(1 / (R / E_MICA + R / E_QUARTZ), rel=1e-12)


def test_a_column_of_bands_has_the_laminate_modulus():
    """Six mica discs on six quartz discs between platens, compressed to rest:
    the platen force over the shortening is the laminate's series stiffness,
    sum of t / E over the bands, plus 1 / k_n,i for the interface and the two
    platen contacts."""
    n_mica, n_quartz = 6, 6
    n = n_mica + n_quartz
    pos = np.column_stack([np.zeros(n), R + 2 * R * np.arange(n)])
    label = [0] * n_mica + [1] * n_quartz
    e_wall = 100 * GPa
    sim = bonded_cluster(pos, np.full(n, R), _material(wall_emod=e_wall), label=label)
    sim.add_wall("bottom", (0.0, 0.0), (0.0, 1.0))
    sim.add_wall("top", (0.0, 2 * R * n), (0.0, -1.0))
    sim.dt = sim.critical_timestep()
    v, steps = 1e-3, 200
    sim.set_wall_velocity("top", (0.0, -v))
    sim.run(steps)
    sim.set_wall_velocity("top", (0.0, 0.0))
    for _ in range(40):
        sim.run(2000)
        if sim.kinetic_energy() < 1e-30:
            break
    shortening = v * steps * sim.dt
    width = 2 * R                                       # a flat joint spans 2 min(R)
    # per unit area of the column: the bands (each mineral contact 2R / E*, the
    # interface contact's halves R / E* each) and the interface itself
    compliance = ((2 * n_mica - 1) * R / E_MICA + (2 * n_quartz - 1) * R / E_QUARTZ
                  + 1 / KN_I) / width
    compliance += 2 / (2 * e_wall)                      # a platen contact: k_n = 2 E_wall
    force = sim.wall_force("top")[1]           # compression positive
    assert force == pytest.approx(shortening / compliance, rel=1e-6)
    assert abs(sim.wall_force("bottom")[1] + sim.wall_force("top")[1]) < 1e-6 * force
    # a laminate of thickness H: 1 / E = (sum t / E_band + 1 / k_n,i) / H
    height = 2 * R * n
    e_laminate = height / ((2 * n_mica - 1) * R / E_MICA + (2 * n_quartz - 1) * R / E_QUARTZ
                           + 1 / KN_I + 2 * width / (2 * e_wall))
    assert force / width / (shortening / height) == pytest.approx(e_laminate, rel=1e-6)


@pytest.mark.parametrize("field, value", [("kn", 0.0), ("ks", -1.0)])
def test_bad_interface_stiffness_is_refused(field, value):
    bad = dict(kn=KN_I, ks=KS_I, **BONDS)
    bad[field] = value
    with pytest.raises(ValueError, match=f"material.mica_quartz.{field} = .* Pa/m is outside"):
        Material(FamilyParams(emod=E_MICA, kratio=KRATIO_MICA, **BONDS),
                 FamilyParams(emod=E_QUARTZ, kratio=KRATIO_QUARTZ, **BONDS),
                 InterfaceParams(**bad)).validate()


def test_interface_strength_is_a_stress():
    """The bond across the interface breaks in tension at its strength in MPa,
    whatever the stiffness in series."""
    strong = dict(BONDS, tensile_strength=5 * MPa, cohesion=1e12)
    mat = Material(FamilyParams(emod=E_MICA, kratio=KRATIO_MICA, **BONDS),
                   FamilyParams(emod=E_QUARTZ, kratio=KRATIO_QUARTZ, **BONDS),
                   InterfaceParams(kn=KN_I, ks=KS_I, **strong))
    sim = bonded_cluster([[0.0, 0.0], [2 * R, 0.0]], [R, R], mat, label=[0, 1])
    kn = sim.fj.kn[0]
    opening = 5 * MPa / kn
    sim.pos[1, 0] += 0.999 * opening
    sim.contact_forces(1e-9)
    assert sim.n_cracks == 0
    sim.pos[1, 0] += 0.002 * opening
    sim.contact_forces(1e-9)
    assert sim.n_cracks == sim.material.n_elements
