"""Microparameters of the three contact families (SI units)."""
from dataclasses import dataclass, field, replace
import math

import numpy as np

from dem_core.parameters import Parameter

FAMILIES = ("mica_mica", "quartz_quartz", "mica_quartz")
MICA, QUARTZ = 0, 1
BONDED_FRACTION_MODES = ("contact", "element")


# SI ranges: the engine checks every material it is given against them
STRENGTH_PARAMETERS = (
    Parameter("tensile_strength", None, 0.0, 1e12, "Pa", "bond tensile strength",
              lo_open=True),
    Parameter("cohesion", None, 0.0, 1e12, "Pa", "bond cohesion", lo_open=True),
    Parameter("friction_angle_deg", None, 0.0, 89.0, "deg", "bond friction angle"),
    Parameter("friction", None, 0.0, 10.0, "1",
              "residual friction coefficient of slits and broken elements"),
    Parameter("bonded_fraction", 0.86, 0.0, 1.0, "1", "share of bonded contacts or elements"),
    # 0 (or below sigma_b^2 / (2 k_n)): brittle, the bond breaks at its strength
    Parameter("fracture_energy", 0.0, 0.0, 1e6, "J/m2",
              "energy a bond dissipates per unit area as it opens to failure"),
)
FAMILY_PARAMETERS = (
    Parameter("emod", None, 0.0, 1e13, "Pa", "flat-joint effective modulus E*", lo_open=True),
    Parameter("kratio", None, 0.0, 100.0, "1", "normal to shear stiffness ratio k_n/k_s",
              lo_open=True),
) + STRENGTH_PARAMETERS
# inf: a welded interface, with no compliance of its own
INTERFACE_PARAMETERS = (
    Parameter("kn", None, 0.0, math.inf, "Pa/m",
              "interface normal stiffness per unit area", lo_open=True),
    Parameter("ks", None, 0.0, math.inf, "Pa/m",
              "interface shear stiffness per unit area", lo_open=True),
) + STRENGTH_PARAMETERS
GLOBAL_PARAMETERS = (
    Parameter("density", 2900.0, 0.0, 1e5, "kg/m3", "disc density", lo_open=True),
    Parameter("n_elements", 4, 1, 16, "1", "elements per flat joint", integer=True),
    Parameter("radius_multiplier", 1.0, 0.0, 1.0, "1",
              "flat-joint half-width as a share of the smaller radius", lo_open=True),
    Parameter("installation_gap_ratio", 0.0, 0.0, 1.0, "1",
              "largest gap bonded at installation, as a share of the packing's mean radius"),
    Parameter("damping", 0.7, 0.0, 0.99, "1", "local damping coefficient"),
    Parameter("wall_emod", 0.0, 0.0, 1e13, "Pa",
              "platen-disc contact modulus (0: the stiffer mineral's E*)"),
)


@dataclass(frozen=True, kw_only=True)
class BondParams:
    """The bonds of a contact family (flat-joint strengths and residual
    friction), which minerals and the interface have alike.

    Attributes
    ----------
    tensile_strength : bond tensile strength sigma_b [Pa].
    cohesion : bond cohesion c_b [Pa].
    friction_angle_deg : bond friction angle phi_b [deg] in tau_c = c_b - sigma tan(phi_b).
    friction : residual (sliding) friction coefficient mu [-].
    bonded_fraction : share of bonded contacts (or elements) at genesis [-].
    fracture_energy : G_f [J/m2], the area under the bond's tension-opening
        curve; above sigma_b^2 / (2 k_n) the bond softens linearly past its
        strength instead of breaking there (dem_core.kernels.flat_joint).
    """
    PARAMETERS = STRENGTH_PARAMETERS
    tensile_strength: float
    cohesion: float
    friction_angle_deg: float
    friction: float
    bonded_fraction: float = 0.86
    fracture_energy: float = 0.0

    def validate(self, owner):
        for p in self.PARAMETERS:
            p.check(getattr(self, p.name), f"{owner}.{p.name}")


@dataclass(frozen=True, kw_only=True)
class FamilyParams(BondParams):
    """Flat-joint microparameters of a mineral's contacts with its own kind:
    its stiffness, ``emod`` E* [Pa] (k_n = E* / (R1 + R2) per unit area) and
    ``kratio`` k_n / k_s [-], and its bonds (BondParams)."""
    PARAMETERS = FAMILY_PARAMETERS
    emod: float
    kratio: float


@dataclass(frozen=True, kw_only=True)
class InterfaceParams(BondParams):
    """Microparameters of the mica-quartz interface, a surface of its own.

    A contact across it is the half of each disc in series with the interface:
    per unit area its normal compliance is R_i / E*_i + R_j / E*_j + 1 / kn (and
    the same in shear, with E*/kratio and ks), so the interface keeps its
    compliance and strength whatever the particle size. ``kn``, ``ks``: normal
    and shear stiffness per unit area [Pa/m] (inf: welded); its bonds as
    BondParams.
    """
    PARAMETERS = INTERFACE_PARAMETERS
    kn: float
    ks: float


def welded_interface(family):
    """An interface with ``family``'s bonds and no compliance of its own: a
    material of one mineral throughout, whatever the labels say."""
    strengths = {p.name: getattr(family, p.name) for p in STRENGTH_PARAMETERS}
    return InterfaceParams(kn=math.inf, ks=math.inf, **strengths)


@dataclass(frozen=True)
class Material:
    """A layered flat-jointed material: the two minerals' FamilyParams (their
    contacts with their own kind) and the InterfaceParams of mica-quartz.

    ``bonded_fraction_mode`` says how the bonded fraction is applied: "contact"
    (PFC flat-jointed material: a contact is wholly bonded or a slit) or
    "element" (each element bonded independently).
    """
    mica_mica: FamilyParams
    quartz_quartz: FamilyParams
    mica_quartz: InterfaceParams
    density: float = 2900.0
    n_elements: int = 4
    radius_multiplier: float = 1.0
    installation_gap_ratio: float = 0.0
    bonded_fraction_mode: str = "contact"
    damping: float = 0.7
    wall_emod: float = field(default=0.0)   # 0: the stiffer mineral's E*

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
        return max(self.mica_mica.emod, self.quartz_quartz.emod)

    def replace(self, **changes):
        return replace(self, **changes)


def family_arrays(material):
    """The kernels' arrays. Strengths and friction per family (index = family
    id); ``emod`` and ``kratio`` per mineral (index = label); ``interface_cn``
    and ``interface_cs`` the compliance per family beyond the two half discs
    [m/Pa] (the interface's 1/kn and 1/ks, zero within a mineral)."""
    fams = [material.family(f) for f in range(3)]
    out = {p.name: np.array([getattr(f, p.name) for f in fams], float)
           for p in STRENGTH_PARAMETERS}
    minerals = (material.mica_mica, material.quartz_quartz)
    out["emod"] = np.array([m.emod for m in minerals], float)
    out["kratio"] = np.array([m.kratio for m in minerals], float)
    out["interface_cn"] = np.array([0.0, 0.0, 1.0 / material.mica_quartz.kn])
    out["interface_cs"] = np.array([0.0, 0.0, 1.0 / material.mica_quartz.ks])
    return out
