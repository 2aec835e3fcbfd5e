"""The effects contract, over every effect of the library (Landlab-style: one
test checks all components)."""
from pathlib import Path
import re

import numpy as np
import pytest

from dem_core.effects import EFFECTS, Effect, check_effects, get
from dem_core.model import Model
from pipeline.run import experiment
from pipeline.run.tasks import make_task, task_id
from pipeline.spec.microparameters import to_material
from pipeline.spec.points import TestSpec

from effects_material import MATERIAL

ROOT = Path(__file__).resolve().parents[2]


def test_the_library_has_the_five_effects_of_the_issue():
    assert {"weak_bedding", "foliation_stiffness", "strength_scatter",
            "foliation_microcracks", "platen_friction"} <= set(EFFECTS)


@pytest.mark.parametrize("name", sorted(EFFECTS))
def test_metadata_is_complete(name):
    e = EFFECTS[name]
    assert isinstance(e, Effect) and e.name == name
    assert len(e.summary) > 150, "one paragraph of physics"
    assert len(e.reference) > 30 and any(ch.isdigit() for ch in e.reference), "a citation"
    assert e.parameters
    for p in e.parameters:
        assert p.lo < p.hi, p
        assert p.lo <= p.default <= p.hi, p
        assert p.units and len(p.doc) > 10, p
    for other in e.conflicts:
        assert name in get(other).conflicts, "conflicts are declared both ways"


@pytest.mark.parametrize("name", sorted(EFFECTS))
def test_off_values_reproduce_the_baseline_bit_for_bit(name):
    off = {p.name: p.default for p in EFFECTS[name].parameters}
    spec = TestSpec(test="ucs", angle_deg=30.0, resolution="tiny", platen_speed=0.05,
                    mica_thickness_mm=12.0, quartz_thickness_mm=12.0)
    mat = to_material(MATERIAL)
    packing = experiment.make_packing(spec)
    base, rb = experiment.run(spec, Model.of(mat), packing)
    with_off, ro = experiment.run(spec, Model.of(mat, {name: off}), packing)
    for k in ("axial_stress", "axial_strain", "lateral_strain"):
        assert np.array_equal(rb.history[k], ro.history[k]), k
    assert base["peak_stress_mpa"] == with_off["peak_stress_mpa"]
    assert base["cracks"] == with_off["cracks"]


@pytest.mark.parametrize("effects, words", [
    ({"weak_bedding": {"strength_ratio": 1.5}},
     r"weak_bedding: strength_ratio = 1.5 is outside the allowed range \[0.05, 1\]"),
    ({"platen_friction": {"friction": -0.1}}, r"friction = -0.1 is outside"),
    ({"gravity": {}}, "unknown effect 'gravity'; the library has: weak_bedding"),
    ({"strength_scatter": {"sigma": 0.2}}, "unknown parameter 'sigma'; allowed: cov"),
    ({"strength_scatter": {"cov": "20 %"}}, "cov must be a number, got '20 %'"),
    ({"foliation_stiffness": {"anisotropy_ratio": True}}, "must be a number"),
    ({"weak_bedding": {"strength_ratio": 0.5}, "foliation_microcracks": {"fraction": 0.1}},
     "effects weak_bedding and foliation_microcracks conflict"),
])
def test_bad_effect_parameters_are_named(effects, words):
    with pytest.raises(ValueError, match=words):
        check_effects(effects)


def test_a_model_with_effects_is_a_new_value():
    base = Model.of(to_material(MATERIAL))
    m = base.with_effects(strength_scatter={"cov": 0.2})
    assert base.effects == () and m is not base
    assert m.effect_values() == {"strength_scatter": {"cov": 0.2}}
    both = m.with_effects(platen_friction={"friction": 0.3})
    assert set(both.effect_values()) == {"strength_scatter", "platen_friction"}
    assert m.with_effects(strength_scatter={"cov": 0.2}) == m       # equal values, equal models
    with pytest.raises(ValueError, match="conflict"):
        both.with_effects(weak_bedding={"strength_ratio": 0.5},
                          foliation_microcracks={"fraction": 0.2})


def test_effects_are_part_of_the_task_hash():
    spec = TestSpec(test="ucs", angle_deg=0.0, resolution="tiny")
    mat = to_material(MATERIAL)

    def tid(effects=None):
        return task_id(make_task(spec, Model.of(mat, effects)))

    plain = tid()
    scatter = tid({"strength_scatter": {"cov": 0.2}})
    other = tid({"strength_scatter": {"cov": 0.3}})
    assert len({plain, scatter, other}) == 3
    # the stored values are explicit, so a default written out hashes the same
    assert tid({"weak_bedding": {"strength_ratio": 0.5}}) == \
        tid({"weak_bedding": {"strength_ratio": 0.5, "joint_friction": 0.5}})


def _foliated(**values):
    """A tiny specimen's packing and its contacts without effects and with
    foliation_stiffness at ``values``, the layering at 30 deg."""
    from dem_core.specimen import Layering, build_specimen
    packing = experiment.make_packing(TestSpec(test="ucs", angle_deg=30.0, resolution="tiny"))
    mat = to_material(MATERIAL)
    layering = Layering(30.0, 0.012, 0.012)
    base = build_specimen(packing, mat, layering).fj
    fj = build_specimen(packing, mat, layering,
                        Model.of(mat, {"foliation_stiffness": values})).fj
    return packing, base, fj


def test_foliation_stiffness_adds_compliance_by_each_contact_orientation():
    """With theta between the contact normal and the layering's normal, 1/k_n
    grows by (A - 1) cos^4 theta + (1/S - 1) sin^2 2 theta and 1/k_s by
    (1/S - 1) cos^2 2 theta: a contact across the layers (normal across them)
    has k_n / A and k_s S, one along them keeps k_n and has k_s S, one at 45 deg
    has k_n / (1 + (A - 1) / 4 + 1/S - 1) and keeps k_s."""
    a, s = 2.5, 0.3
    packing, base, fj = _foliated(anisotropy_ratio=a, shear_ratio=s)
    d = packing.pos[base.j] - packing.pos[base.i]
    cos_layer = np.abs(d @ np.array([np.cos(np.radians(30.0)), np.sin(np.radians(30.0))])) \
        / np.hypot(d[:, 0], d[:, 1])
    theta = np.arccos(np.sqrt(1.0 - cos_layer ** 2))
    assert np.allclose(base.kn / fj.kn, 1.0 + (a - 1.0) * np.cos(theta) ** 4
                       + (1.0 / s - 1.0) * np.sin(2 * theta) ** 2, rtol=1e-12)
    assert np.allclose(base.ks / fj.ks, 1.0 + (1.0 / s - 1.0) * np.cos(2 * theta) ** 2,
                       rtol=1e-12)
    across, along = cos_layer < 0.05, cos_layer > 0.9987
    oblique = np.abs(cos_layer - np.sqrt(0.5)) < 0.02
    for group in (across, along, oblique):
        assert group.sum() > 10
    assert np.allclose(fj.kn[across] / base.kn[across], 1.0 / a, rtol=0.02)
    assert np.allclose(fj.ks[across] / base.ks[across], s, rtol=0.02)
    # within 3 deg of the layering a normal's sin^2 2 theta is up to 0.011
    assert np.allclose(fj.kn[along], base.kn[along], rtol=0.03)
    assert np.allclose(fj.ks[along] / base.ks[along], s, rtol=0.02)
    assert np.allclose(fj.kn[oblique] / base.kn[oblique],
                       1.0 / (1.0 + (a - 1.0) / 4.0 + 1.0 / s - 1.0), rtol=0.05)
    assert np.allclose(fj.ks[oblique], base.ks[oblique], rtol=0.05)
    # the anisotropy ratio alone leaves every shear stiffness as it was, bit for bit
    assert np.array_equal(_foliated(anisotropy_ratio=a)[2].ks, base.ks)


# numpy array functions whose code the CPU picks: their AVX-512 versions round
# differently from libm in some per cent of values (squares are exact products)
DISPATCHED = re.compile(r"\bnp\.(exp|expm1|exp2|log|log1p|log2|log10|power|float_power|"
                        r"sin|cos|tan|arcsin|arccos|arctan|arctan2|sinh|cosh|tanh|cbrt)\("
                        r"|[\w)\]]\s*\*\*(?!\s*2\b)")


def test_effects_use_no_cpu_dispatched_array_functions():
    """The same study gives the same numbers on every machine only if an
    effect's per-contact values do: a last-bit difference in one stiffness grows
    into a different test (foliation_stiffness with A = 2 gave E up to 20 % apart
    on two CPUs when it took cos^4 by numpy's power), one in a strength wherever
    a stress comes within it."""
    for path in sorted((ROOT / "dem_core" / "effects").glob("*.py")):
        for no, line in enumerate(path.read_text().splitlines(), 1):
            code = line.split("#")[0]
            assert not DISPATCHED.search(code), f"{path.name}:{no}: {line.strip()}"


def test_foliation_stiffness_factors_are_those_of_scalar_arithmetic():
    """Its compliance factors from the layering cosine by products and sums
    only, bit for bit what IEEE arithmetic on each contact alone gives,
    whatever the CPU."""
    from dem_core.effects.base import SpecimenContext, orientation_cos
    a, s = 2.5, 0.3
    packing, base, fj = _foliated(anisotropy_ratio=a, shear_ratio=s)
    angle = np.radians(30.0)
    direction = np.array([np.cos(angle), np.sin(angle)])
    cos = orientation_cos(base, SpecimenContext(packing.pos, packing.rad, direction, 0))
    soft = 1.0 / s - 1.0
    pair = [4.0 * (1.0 - c * c) * (c * c) for c in cos.tolist()]
    normal = [1.0 + (a - 1.0) * ((1.0 - c * c) * (1.0 - c * c)) + soft * p
              for c, p in zip(cos.tolist(), pair)]
    assert np.array_equal(fj.kn, [k / x for k, x in zip(base.kn.tolist(), normal)])
    assert np.array_equal(fj.ks, [k / (1.0 + soft * (1.0 - p))
                                  for k, p in zip(base.ks.tolist(), pair)])
