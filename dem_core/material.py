"""Microparameters of the three contact families (SI units)."""
from dataclasses import dataclass, field, fields, replace

import numpy as np

from dem_core.parameters import Parameter

FAMILIES = ("mica_mica", "quartz_quartz", "mica_quartz")
MICA, QUARTZ = 0, 1
BONDED_FRACTION_MODES = ("contact", "element")


# SI ranges: the engine checks every material it is given against them
FAMILY_PARAMETERS = (
    Parameter("emod", None, 0.0, 1e13, "Pa", "flat-joint effective modulus E*", lo_open=True),
    Parameter("kratio", None, 0.0, 100.0, "1", "normal to shear stiffness ratio k_n/k_s",
              lo_open=True),
    Parameter("tensile_strength", None, 0.0, 1e12, "Pa", "bond tensile strength",
              lo_open=True),
    Parameter("cohesion", None, 0.0, 1e12, "Pa", "bond cohesion", lo_open=True),
    Parameter("friction_angle_deg", None, 0.0, 89.0, "deg", "bond friction angle"),
    Parameter("friction", None, 0.0, 10.0, "1",
              "residual friction coefficient of slits and broken elements"),
    Parameter("bonded_fraction", 0.86, 0.0, 1.0, "1", "share of bonded contacts or elements"),
)
GLOBAL_PARAMETERS = (
    Parameter("density", 2900.0, 0.0, 1e5, "kg/m3", "disc density", lo_open=True),
    Parameter("n_elements", 4, 1, 16, "1", "elements per flat joint", integer=True),
    Parameter("radius_multiplier", 1.0, 0.0, 1.0, "1",
              "flat-joint half-width as a share of the smaller radius", lo_open=True),
    Parameter("installation_gap_ratio", 0.0, 0.0, 1.0, "1",
              "largest gap bonded at installation, as a share of the packing's mean radius"),
    Parameter("damping", 0.7, 0.0, 0.99, "1", "local damping coefficient"),
    Parameter("wall_emod", 0.0, 0.0, 1e13, "Pa",
              "platen-disc contact modulus (0: the stiffest family's E*)"),
)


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
        for p in FAMILY_PARAMETERS:
            p.check(getattr(self, p.name), f"{owner}.{p.name}")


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
        for p in GLOBAL_PARAMETERS:
            p.check(getattr(self, p.name), f"material.{p.name}")
        # the engine sizes arrays with it: a float that is whole is still no count
        if not isinstance(self.n_elements, int):
            raise ValueError(f"material.n_elements = {self.n_elements!r} must be an "
                             "integer in [1, 16]")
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
