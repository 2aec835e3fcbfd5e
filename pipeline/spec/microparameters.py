"""Microparameters at the user boundary (MPa, GPa, deg) and their SI model.

A material is a mapping with one entry per contact family, each naming the
parameters of ``FAMILY_FIELDS``, plus optional ``GLOBAL_FIELDS``.
``to_material`` checks names, types and ranges in the user's units and
converts to ``dem_core.material.Material``.
"""
from dataclasses import replace

from dem_core.material import (BONDED_FRACTION_MODES, FAMILIES, FAMILY_PARAMETERS,
                               GLOBAL_PARAMETERS, FamilyParams, Material)
from dem_core.model import Model


def _user(engine_name, name, factor=1, units=None, **changes):
    """(user-unit Parameter, engine name, factor) of an engine parameter: the
    user's value x factor is the engine's SI value."""
    p = next(p for p in FAMILY_PARAMETERS + GLOBAL_PARAMETERS if p.name == engine_name)
    default = p.default if p.default is None or factor == 1 else p.default / factor
    scaled = dict(name=name, default=default,
                  lo=p.lo / factor, hi=p.hi / factor, units=units or p.units)
    user = replace(p, **{**scaled, **changes})
    return user, engine_name, factor


FAMILY_FIELDS = {f[0].name: f for f in (
    _user("emod", "emod_gpa", 1e9, "GPa"),
    _user("kratio", "kratio"),
    _user("tensile_strength", "tensile_strength_mpa", 1e6, "MPa"),
    _user("cohesion", "cohesion_mpa", 1e6, "MPa"),
    _user("friction_angle_deg", "friction_angle_deg"),
    _user("friction", "friction"),
    _user("bonded_fraction", "bonded_fraction"),
)}
GLOBAL_FIELDS = {f[0].name: f for f in (
    _user("density", "density"),
    _user("n_elements", "n_elements"),
    _user("installation_gap_ratio", "installation_gap_ratio"),
    _user("damping", "damping"),
    _user("wall_emod", "platen_emod_gpa", 1e9, "GPa", default=None, lo_open=True,
          doc="platen-disc contact modulus (absent: the stiffest family's E*)"),
)}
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
            engine: p.check(entry[name], f"material.{fam}.{name}") * factor
            for name, (p, engine, factor) in FAMILY_FIELDS.items()})
    glob = {engine: p.check(spec[name], f"material.{name}") * factor
            for name, (p, engine, factor) in GLOBAL_FIELDS.items() if name in spec}
    for name, choices in CHOICE_FIELDS.items():
        if name in spec:
            if spec[name] not in choices:
                raise ValueError(f"material.{name} = {spec[name]!r} must be one of "
                                 f"{', '.join(choices)}")
            glob[name] = spec[name]
    return Material(**fams, **glob).validate()


def to_model(material, effects=None):
    """The engine's Model of a user-unit material with ``effects``
    ({name: {parameter: value}}) switched on."""
    return Model.of(to_material(material), effects)
