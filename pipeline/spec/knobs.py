"""Calibration knobs: each multiplies one or more microparameters of every
contact family, so that the ratios between mica, quartz and mica-quartz
contacts stay as the study gives them."""
import copy

from dem_core.material import FAMILIES
from dem_core.parameters import Parameter


def _knob(name, lo, hi, doc):
    return Parameter(name, 1.0, lo, hi, "1", doc)


KNOBS = {k.name: k for k in (
    _knob("emod_scale", 0.01, 1000.0, "multiplies every family's E* [GPa]"),
    _knob("strength_scale", 0.01, 100.0,
          "multiplies every family's bond tensile strength and cohesion"),
    _knob("cohesion_scale", 0.01, 100.0, "multiplies every family's bond cohesion [MPa] (again)"),
    _knob("friction_angle_scale", 0.1, 8.0, "multiplies every family's bond friction angle [deg]"),
    _knob("bonded_fraction_scale", 0.05, 1.16, "multiplies every family's bonded fraction"),
    _knob("kratio_scale", 0.1, 10.0, "multiplies every family's k_n / k_s"),
    _knob("friction_scale", 0.1, 100.0,
          "multiplies every family's residual friction coefficient"),
)}
# the family fields (pipeline.spec.microparameters) each knob multiplies
KNOB_FIELDS = {"emod_scale": ("emod_gpa",),
               "strength_scale": ("tensile_strength_mpa", "cohesion_mpa"),
               "cohesion_scale": ("cohesion_mpa",),
               "friction_angle_scale": ("friction_angle_deg",),
               "bonded_fraction_scale": ("bonded_fraction",),
               "kratio_scale": ("kratio",),
               "friction_scale": ("friction",)}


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
            for f in KNOB_FIELDS[name]:
                out[fam][f] *= value
    for fam in FAMILIES:
        if out[fam]["friction_angle_deg"] > 89.0:
            raise ValueError(f"friction_angle_scale makes material.{fam}.friction_angle_deg "
                             f"{out[fam]['friction_angle_deg']:.1f} deg, above the allowed 89")
    return out
