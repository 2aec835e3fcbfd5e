"""Calibration knobs: each multiplies one or more microparameters of every
contact family, so that the ratios between mica, quartz and mica-quartz
contacts stay as the study gives them."""
import copy

from dem_core.material import FAMILIES
from dem_core.parameters import Parameter


def _knob(name, lo, hi, doc):
    return Parameter(name, 1.0, lo, hi, "1", doc)


KNOBS = {k.name: k for k in (
    _knob("emod_scale", 0.01, 1000.0,
          "multiplies every mineral's E* [GPa] and the interface's stiffnesses [GPa/m]"),
    _knob("strength_scale", 0.01, 100.0,
          "multiplies every family's bond tensile strength and cohesion"),
    _knob("cohesion_scale", 0.01, 100.0, "multiplies every family's bond cohesion [MPa] (again)"),
    _knob("friction_angle_scale", 0.1, 8.0, "multiplies every family's bond friction angle [deg]"),
    _knob("bonded_fraction_scale", 0.05, 1.16, "multiplies every family's bonded fraction"),
    _knob("kratio_scale", 0.1, 10.0,
          "multiplies every family's k_n / k_s (the interface's by dividing its k_s)"),
    _knob("friction_scale", 0.1, 100.0,
          "multiplies every family's residual friction coefficient"),
    _knob("fracture_energy_scale", 0.01, 100.0,
          "multiplies every family's bond fracture energy [J/m2]"),
)}
# the family fields (pipeline.spec.microparameters) each knob scales, with the
# power of the knob that multiplies them; a family without the field is left alone
KNOB_FIELDS = {"emod_scale": (("emod_gpa", 1), ("normal_stiffness_gpa_per_m", 1),
                              ("shear_stiffness_gpa_per_m", 1)),
               "strength_scale": (("tensile_strength_mpa", 1), ("cohesion_mpa", 1)),
               "cohesion_scale": (("cohesion_mpa", 1),),
               "friction_angle_scale": (("friction_angle_deg", 1),),
               "bonded_fraction_scale": (("bonded_fraction", 1),),
               "kratio_scale": (("kratio", 1), ("shear_stiffness_gpa_per_m", -1)),
               "friction_scale": (("friction", 1),),
               "fracture_energy_scale": (("fracture_energy_j_per_m2", 1),)}


def knob_acts(name, material):
    """Whether knob ``name`` scales anything in the user-unit ``material``: a
    scale on a field no family has, or has at zero, changes nothing."""
    fields = [f for f, _ in KNOB_FIELDS[name]]
    return any(material[fam].get(f, 0.0) for fam in FAMILIES for f in fields)


FRICTION_ANGLE_MAX_DEG = 89.0


def knob_range(name, material):
    """(lo, hi) of knob ``name`` on the user-unit ``material``: its own range,
    narrowed so that the scaled material stays valid (a bond friction angle
    below FRICTION_ANGLE_MAX_DEG), so that a fit may search all of it."""
    lo, hi = KNOBS[name].lo, KNOBS[name].hi
    if name == "friction_angle_scale":
        steepest = max(material[fam]["friction_angle_deg"] for fam in FAMILIES)
        if steepest > 0:
            # a hair inside, so that exp(log(hi)) cannot round past the limit
            hi = min(hi, FRICTION_ANGLE_MAX_DEG / steepest * (1.0 - 1e-9))
    return lo, hi


def scaled_material(base, knobs):
    """The base user-unit material with each knob applied to all families;
    ValueError naming the knob when a value is out of its range or would push a
    microparameter out of its own."""
    out = copy.deepcopy(base)
    for name, value in knobs.items():
        if name not in KNOBS:
            raise ValueError(f"calibration knob {name!r} is unknown; allowed: "
                             f"{', '.join(KNOBS)}")
        KNOBS[name].check(value, f"calibration knob {name}")
        for fam in FAMILIES:
            for f, power in KNOB_FIELDS[name]:
                if f in out[fam]:
                    out[fam][f] *= value ** power
    for fam in FAMILIES:
        if out[fam]["friction_angle_deg"] > FRICTION_ANGLE_MAX_DEG:
            raise ValueError(f"friction_angle_scale makes material.{fam}.friction_angle_deg "
                             f"{out[fam]['friction_angle_deg']:.1f} deg, above the allowed "
                             f"{FRICTION_ANGLE_MAX_DEG:g}")
    return out
