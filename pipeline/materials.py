"""Microparameters at the user boundary (MPa, GPa, deg) and their SI model.

A material is a mapping with one entry per contact family, each naming the
parameters of ``FAMILY_FIELDS``, plus optional ``GLOBAL_FIELDS``.
``to_material`` checks names, types and ranges in the user's units and
converts to ``dem_core.material.Material``.
"""
from dataclasses import dataclass

from dem_core.material import BONDED_FRACTION_MODES, FAMILIES, FamilyParams, Material


@dataclass(frozen=True)
class Field:
    engine_name: str
    factor: float          # user value x factor = SI value
    lo: float
    hi: float
    lo_open: bool = False
    kind: type = float
    units: str = ""


FAMILY_FIELDS = {
    "emod_gpa": Field("emod", 1e9, 0.0, 1e4, True, units="GPa"),
    "kratio": Field("kratio", 1.0, 0.0, 100.0, True, units="-"),
    "tensile_strength_mpa": Field("tensile_strength", 1e6, 0.0, 1e6, True, units="MPa"),
    "cohesion_mpa": Field("cohesion", 1e6, 0.0, 1e6, True, units="MPa"),
    "friction_angle_deg": Field("friction_angle_deg", 1.0, 0.0, 89.0, units="deg"),
    "friction": Field("friction", 1.0, 0.0, 10.0, units="-"),
    "bonded_fraction": Field("bonded_fraction", 1.0, 0.0, 1.0, units="-"),
}
GLOBAL_FIELDS = {
    "density": Field("density", 1.0, 0.0, 1e5, True, units="kg/m3"),
    "n_elements": Field("n_elements", 1, 1, 16, kind=int, units="-"),
    "installation_gap_ratio": Field("installation_gap_ratio", 1.0, 0.0, 1.0, units="-"),
    "damping": Field("damping", 1.0, 0.0, 0.99, units="-"),
    "platen_emod_gpa": Field("wall_emod", 1e9, 0.0, 1e4, True, units="GPa"),
}
CHOICE_FIELDS = {"bonded_fraction_mode": BONDED_FRACTION_MODES}

# The paper's Table 3: "Mica" = mica-mica contacts, "Quartz" = quartz-quartz,
# "Contact" = mica-quartz. "Friction ratio" is read as the residual friction
# coefficient and "internal friction angle" as the bond friction angle.
PAPER_TABLE3 = {
    "mica_mica": dict(tensile_strength_mpa=13.0, cohesion_mpa=85.0, friction=0.08,
                      friction_angle_deg=10.0, emod_gpa=7.3, kratio=3.0, bonded_fraction=0.86),
    "quartz_quartz": dict(tensile_strength_mpa=10.0, cohesion_mpa=75.0, friction=0.08,
                          friction_angle_deg=8.0, emod_gpa=2.4, kratio=2.0,
                          bonded_fraction=0.86),
    "mica_quartz": dict(tensile_strength_mpa=7.0, cohesion_mpa=30.0, friction=0.02,
                        friction_angle_deg=5.0, emod_gpa=0.7, kratio=2.0, bonded_fraction=0.86),
    "density": 2900.0,
    "n_elements": 4,
    "installation_gap_ratio": 0.1,
}


def check_value(where, f, value):
    """The value in user units, or ValueError naming ``where`` and the range."""
    units = f" {f.units}" if f.units else ""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value:
        raise ValueError(f"{where} must be a number{f' in{units}' if units else ''}, "
                         f"got {value!r}")
    if f.kind is int and int(value) != value:
        raise ValueError(f"{where} must be a whole number, got {value!r}")
    if (value <= f.lo if f.lo_open else value < f.lo) or value > f.hi:
        left = "(" if f.lo_open else "["
        raise ValueError(f"{where} = {value!r}{units} is outside the allowed range "
                         f"{left}{f.lo:g}, {f.hi:g}]")
    return f.kind(value)


def _unknown(where, names, allowed):
    bad = sorted(set(names) - set(allowed))
    if bad:
        raise ValueError(f"{where}: unknown parameter {bad[0]!r}; allowed: "
                         f"{', '.join(allowed)}")


def to_material(spec):
    """SI ``Material`` from a user-unit mapping; every error names the field."""
    if not isinstance(spec, dict):
        raise ValueError("material must be a mapping with one entry per contact family")
    _unknown("material", spec, FAMILIES + tuple(GLOBAL_FIELDS) + tuple(CHOICE_FIELDS))
    fams = {}
    for fam in FAMILIES:
        entry = spec.get(fam)
        if entry is None:
            raise ValueError(f"material.{fam} is missing (every contact family needs its "
                             "microparameters)")
        if not isinstance(entry, dict):
            raise ValueError(f"material.{fam} must be a mapping of parameters")
        _unknown(f"material.{fam}", entry, tuple(FAMILY_FIELDS))
        for name in FAMILY_FIELDS:
            if name not in entry:
                raise ValueError(f"material.{fam}.{name} is missing")
        fams[fam] = FamilyParams(**{
            f.engine_name: check_value(f"material.{fam}.{name}", f, entry[name]) * f.factor
            for name, f in FAMILY_FIELDS.items()})
    glob = {f.engine_name: check_value(f"material.{name}", f, spec[name]) * f.factor
            for name, f in GLOBAL_FIELDS.items() if name in spec}
    for name, choices in CHOICE_FIELDS.items():
        if name in spec:
            if spec[name] not in choices:
                raise ValueError(f"material.{name} = {spec[name]!r} must be one of "
                                 f"{', '.join(choices)}")
            glob[name] = spec[name]
    return Material(**fams, **glob).validate()
