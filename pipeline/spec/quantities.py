"""The quantities a virtual test measures and a lab reports, declared once:
name (as in measurement files and the study dataset), the tests that measure
it, its key in a task record, units, long name and the range a measured value
may take. The per-angle rock properties (UCS, E, c, phi, sigma_t) are
quantities at one kind of point."""
from dataclasses import dataclass


@dataclass(frozen=True)
class Quantity:
    name: str
    tests: tuple            # tests that measure it ("envelope": a Mohr-Coulomb fit)
    record_key: str         # key in a task record; None for envelope quantities
    units: str
    long_name: str
    limits: tuple           # allowed measured range (lo, hi]; 0 allowed for ratios
    label: str              # short name for axes and tables


QUANTITIES = {q.name: q for q in (
    Quantity("peak_stress", ("ucs", "triaxial"), "peak_stress_mpa", "MPa",
             "peak axial stress sigma_1 (compression positive)", (0, 1e4), "peak stress"),
    Quantity("youngs_modulus", ("ucs", "triaxial"), "youngs_modulus_gpa", "GPa",
             "Young's modulus, tangent at 50 % of peak (ISRM), central gauge", (0, 1e4),
             "Young's modulus"),
    Quantity("poisson_ratio", ("ucs", "triaxial"), "poisson_ratio", "1",
             "Poisson's ratio at 40-60 % of peak, central gauge", (0, 0.5),
             "Poisson's ratio"),
    Quantity("crack_initiation_stress", ("ucs", "triaxial"), "crack_initiation_stress_mpa",
             "MPa", "crack initiation stress sigma_ci: axial stress at the onset of the "
             "crack count", (0, 1e4), "crack initiation stress"),
    Quantity("crack_damage_stress", ("ucs", "triaxial"), "crack_damage_stress_mpa", "MPa",
             "crack damage stress sigma_cd: axial stress at the reversal of the volumetric "
             "strain", (0, 1e4), "crack damage stress"),
    Quantity("tensile_strength", ("brazilian",), "tensile_strength_mpa", "MPa",
             "Brazilian tensile strength 2F/(pi D t)", (0, 1e3), "tensile strength"),
    Quantity("cohesion", ("envelope",), None, "MPa",
             "cohesion from a linear Mohr-Coulomb fit of peak sigma_1 vs sigma_3", (0, 1e4),
             "cohesion"),
    Quantity("friction_angle", ("envelope",), None, "deg",
             "friction angle from the same Mohr-Coulomb fit", (0, 90), "friction angle"),
)}
MEASURED_TESTS = ("ucs", "triaxial", "brazilian", "envelope")
# tables and messages say "deg"; files follow CF, whose units are UDUNITS spellings
_UDUNITS = {"deg": "degree"}


def cf_units(units):
    """``units`` as the UDUNITS vocabulary spells them (for netCDF attributes)."""
    return _UDUNITS.get(units, units)


# {quantity: key in a task record}
RECORD_KEYS = {q.name: q.record_key for q in QUANTITIES.values() if q.record_key}


def quantities_of(test):
    """Names of the quantities a row of ``test`` may report, in declared order."""
    return tuple(q.name for q in QUANTITIES.values() if test in q.tests)


def record_key(test, quantity):
    """Key of ``quantity`` in a task record of ``test``, or None when a single
    virtual test does not give it (an envelope quantity, or a mismatch)."""
    q = QUANTITIES.get(quantity)
    return q.record_key if q is not None and test in q.tests else None


@dataclass(frozen=True)
class Property:
    """A per-angle rock property: ``quantity`` on ``test`` rows (UCS is the
    peak stress of the unconfined test)."""
    name: str
    quantity: str
    test: str
    label: str

    @property
    def units(self):
        return QUANTITIES[self.quantity].units


PROPERTIES = {p.name: p for p in (
    Property("ucs", "peak_stress", "ucs", "UCS"),
    Property("youngs_modulus", "youngs_modulus", "ucs", "Young's modulus"),
    Property("cohesion", "cohesion", "envelope", "cohesion"),
    Property("friction_angle", "friction_angle", "envelope", "friction angle"),
    Property("tensile_strength", "tensile_strength", "brazilian", "tensile strength"),
)}
