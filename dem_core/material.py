"""Microparameters of the three contact families (SI units)."""
from dataclasses import dataclass, field, fields, replace
import math

import numpy as np

FAMILIES = ("mica_mica", "quartz_quartz", "mica_quartz")
MICA, QUARTZ = 0, 1
BONDED_FRACTION_MODES = ("contact", "element")


def _check_range(owner, name, value, lo, hi, lo_open=False):
    if not isinstance(value, (int, float)) or isinstance(value, bool) or math.isnan(value):
        raise ValueError(f"{owner}.{name} must be a number, got {value!r}")
    bad_lo = value <= lo if lo_open else value < lo
    if bad_lo or value > hi:
        left = "(" if lo_open else "["
        raise ValueError(f"{owner}.{name} = {value!r} is outside the allowed range "
                         f"{left}{lo:g}, {hi:g}]")


@dataclass(frozen=True)
class FamilyParams:
    """Flat-joint microparameters of one contact family.

    Attributes
    ----------
    emod : effective modulus E* [Pa]; k_n = E* / (R1 + R2) per unit area.
    kratio : k_n / k_s [-].
    tensile_strength : bond tensile strength sigma_b [Pa].
    cohesion : bond cohesion c_b [Pa].
    friction_angle_deg : bond friction angle phi_b [deg] in tau_c = c_b - sigma tan(phi_b).
    friction : residual (sliding) friction coefficient mu [-].
    bonded_fraction : share of bonded contacts (or elements) at genesis [-].
    """
    emod: float
    kratio: float
    tensile_strength: float
    cohesion: float
    friction_angle_deg: float
    friction: float
    bonded_fraction: float = 0.86

    def validate(self, owner):
        _check_range(owner, "emod", self.emod, 0.0, 1e13, lo_open=True)
        _check_range(owner, "kratio", self.kratio, 0.0, 100.0, lo_open=True)
        _check_range(owner, "tensile_strength", self.tensile_strength, 0.0, 1e12, lo_open=True)
        _check_range(owner, "cohesion", self.cohesion, 0.0, 1e12, lo_open=True)
        _check_range(owner, "friction_angle_deg", self.friction_angle_deg, 0.0, 89.0)
        _check_range(owner, "friction", self.friction, 0.0, 10.0)
        _check_range(owner, "bonded_fraction", self.bonded_fraction, 0.0, 1.0)


@dataclass(frozen=True)
class Material:
    """A layered flat-jointed material: one FamilyParams per contact family.

    ``bonded_fraction_mode`` says how the bonded fraction is applied: "contact"
    (PFC flat-jointed material: a contact is wholly bonded or a slit) or
    "element" (each element bonded independently).
    """
    mica_mica: FamilyParams
    quartz_quartz: FamilyParams
    mica_quartz: FamilyParams
    density: float = 2900.0
    n_elements: int = 4
    radius_multiplier: float = 1.0
    installation_gap_ratio: float = 0.0
    bonded_fraction_mode: str = "contact"
    damping: float = 0.7
    wall_emod: float = field(default=0.0)   # 0: the stiffest family's E*

    def validate(self):
        for name in FAMILIES:
            getattr(self, name).validate(f"material.{name}")
        _check_range("material", "density", self.density, 0.0, 1e5, lo_open=True)
        if not isinstance(self.n_elements, int) or not 1 <= self.n_elements <= 16:
            raise ValueError(f"material.n_elements = {self.n_elements!r} must be an "
                             "integer in [1, 16]")
        _check_range("material", "radius_multiplier", self.radius_multiplier, 0.0, 1.0, lo_open=True)
        _check_range("material", "installation_gap_ratio", self.installation_gap_ratio, 0.0, 1.0)
        _check_range("material", "damping", self.damping, 0.0, 0.99)
        _check_range("material", "wall_emod", self.wall_emod, 0.0, 1e13)
        if self.bonded_fraction_mode not in BONDED_FRACTION_MODES:
            raise ValueError(f"material.bonded_fraction_mode = {self.bonded_fraction_mode!r}"
                             f" must be one of {BONDED_FRACTION_MODES}")
        return self

    def family(self, index):
        return getattr(self, FAMILIES[index])

    def platen_emod(self):
        if self.wall_emod > 0.0:
            return self.wall_emod
        return max(self.family(f).emod for f in range(3))

    def replace(self, **changes):
        return replace(self, **changes)


def family_arrays(material):
    """Per-family arrays (index = family id) used by the kernels."""
    fams = [material.family(f) for f in range(3)]
    return {name.name: np.array([getattr(f, name.name) for f in fams], float)
            for name in fields(FamilyParams)}
