"""Microparameters at the user boundary (MPa, GPa, deg) and their SI model.

A material is a mapping with one entry per contact family: the minerals'
(mica_mica, quartz_quartz) name the parameters of ``FAMILY_FIELDS``, the
mica-quartz interface those of ``INTERFACE_FIELDS``; plus optional
``GLOBAL_FIELDS``.
``to_material`` checks names, types and ranges in the user's units and
converts to ``dem_core.material.Material``.
"""
from dataclasses import replace

from dem_core.material import (BONDED_FRACTION_MODES, FAMILIES, FAMILY_PARAMETERS,
                               GLOBAL_PARAMETERS, INTERFACE_PARAMETERS, FamilyParams,
                               InterfaceParams, Material)
from dem_core.model import Model


def _user(engine_name, name, factor=1, units=None, **changes):
    """(user-unit Parameter, engine name, factor) of an engine parameter: the
    user's value x factor is the engine's SI value."""
    p = next(p for p in FAMILY_PARAMETERS + INTERFACE_PARAMETERS + GLOBAL_PARAMETERS
             if p.name == engine_name)
    default = p.default if p.default is None or factor == 1 else p.default / factor
    scaled = dict(name=name, default=default,
                  lo=p.lo / factor, hi=p.hi / factor, units=units or p.units)
    user = replace(p, **{**scaled, **changes})
    return user, engine_name, factor


_STRENGTH_FIELDS = (
    _user("tensile_strength", "tensile_strength_mpa", 1e6, "MPa"),
    _user("cohesion", "cohesion_mpa", 1e6, "MPa"),
    _user("friction_angle_deg", "friction_angle_deg"),
    _user("friction", "friction"),
    _user("bonded_fraction", "bonded_fraction"),
    _user("fracture_energy", "fracture_energy_j_per_m2"),
)
# fields a family may leave out: their default switches them off
OPTIONAL_FIELDS = ("fracture_energy_j_per_m2",)
FAMILY_FIELDS = {f[0].name: f for f in (
    _user("emod", "emod_gpa", 1e9, "GPa"),
    _user("kratio", "kratio"),
) + _STRENGTH_FIELDS}
INTERFACE_FIELDS = {f[0].name: f for f in (
    _user("kn", "normal_stiffness_gpa_per_m", 1e9, "GPa/m"),
    _user("ks", "shear_stiffness_gpa_per_m", 1e9, "GPa/m"),
) + _STRENGTH_FIELDS}
INTERFACE = "mica_quartz"


def interface_from_contact(contact, mica, quartz, mean_radius_mm):
    """Interface stiffnesses [GPa/m] equivalent to a contact family given as
    E* [GPa] and kratio (as PFC's flat-jointed material has it) at particles of
    ``mean_radius_mm``: the contact's compliance 2R / E* less the two half
    discs', R / E*_mica + R / E*_quartz (and in shear with E*/kratio).
    ValueError when the contact is stiffer than its two half discs."""
    r = mean_radius_mm * 1e-3
    out = {}
    for name, ratio in (("normal_stiffness_gpa_per_m", lambda f: 1.0),
                        ("shear_stiffness_gpa_per_m", lambda f: f["kratio"])):
        own = r * (2.0 * ratio(contact) / contact["emod_gpa"] - ratio(mica) / mica["emod_gpa"]
                   - ratio(quartz) / quartz["emod_gpa"])
        if own <= 0:
            raise ValueError(f"a contact of E* {contact['emod_gpa']} GPa is stiffer than its "
                             "two half discs: the interface would need a negative compliance")
        out[name] = 1.0 / own
    return out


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
_TABLE3_MICA = dict(tensile_strength_mpa=13.0, cohesion_mpa=85.0, friction=0.08,
                    friction_angle_deg=10.0, emod_gpa=7.3, kratio=3.0, bonded_fraction=0.86)
_TABLE3_QUARTZ = dict(tensile_strength_mpa=10.0, cohesion_mpa=75.0, friction=0.08,
                      friction_angle_deg=8.0, emod_gpa=2.4, kratio=2.0, bonded_fraction=0.86)
_TABLE3_CONTACT_STIFFNESS = dict(emod_gpa=0.7, kratio=2.0)
PAPER_TABLE3 = {
    "mica_mica": _TABLE3_MICA,
    "quartz_quartz": _TABLE3_QUARTZ,
    # the contact's E* is the paper's at its particles (U(0.4, 0.6) mm, mean
    # 0.5 mm), as an interface of its own: 868 GPa/m normal, 447 GPa/m shear
    "mica_quartz": dict(tensile_strength_mpa=7.0, cohesion_mpa=30.0, friction=0.02,
                        friction_angle_deg=5.0, bonded_fraction=0.86,
                        **interface_from_contact(_TABLE3_CONTACT_STIFFNESS, _TABLE3_MICA,
                                                 _TABLE3_QUARTZ, 0.5)),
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
        fields, kind = ((INTERFACE_FIELDS, InterfaceParams) if fam == INTERFACE
                        else (FAMILY_FIELDS, FamilyParams))
        if fam == INTERFACE and "emod_gpa" in entry:
            raise ValueError(
                f"material.{fam}.emod_gpa: the mica-quartz interface is a surface with a "
                "stiffness per unit area, normal_stiffness_gpa_per_m and "
                "shear_stiffness_gpa_per_m (interface_from_contact converts a contact E* "
                "and kratio at a given particle size)")
        _unknown(f"material.{fam}", entry, tuple(fields))
        for name in fields:
            if name not in entry and name not in OPTIONAL_FIELDS:
                raise ValueError(f"material.{fam}.{name} is missing")
        fams[fam] = kind(**{
            engine: p.check(entry[name], f"material.{fam}.{name}") * factor
            for name, (p, engine, factor) in fields.items() if name in entry})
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
