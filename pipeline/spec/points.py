"""Where a virtual test is run: a Point (test, layering angle, confinement
and, for the rectangular specimens, their slenderness), and the one home of
the rule that ties the test to the confinement: ``ucs`` at confinement 0,
``triaxial`` (the biaxial test in 2D) above 0, and ``brazilian`` unconfined.
A TestSpec is a Point of a study with everything else that fixes a virtual
test's result."""
from dataclasses import dataclass
import math

from dem_core.lab import Loading
from dem_core.lab.biaxial import check_boundary
from dem_core.lab.brazilian import check_jaws
from pipeline.spec.resolution import PAPER_RADII_MM, resolution as get_resolution

TESTS = ("ucs", "triaxial", "brazilian")
# height / width of the rectangular specimens of ucs and triaxial tests: the
# standard 2:1 core (width 54 mm); shorter specimens feel the platens' end
# friction more, which is how a lab tells it from a stronger rock
SLENDERNESS = 2.0
SLENDERNESS_RANGE = (0.5, 3.0)


def compression_test(confinement_mpa):
    """The compression test run at a confinement [MPa]."""
    return "ucs" if confinement_mpa == 0 else "triaxial"


@dataclass(frozen=True, order=True)
class Point:
    test: str
    angle_deg: float
    confinement_mpa: float = 0.0
    slenderness: float = SLENDERNESS

    def check(self):
        """The point, or ValueError naming the field that breaks the rule."""
        if self.test not in TESTS:
            raise ValueError(f"test = {self.test!r} is not one of {', '.join(TESTS)}")
        a = self.angle_deg
        if isinstance(a, bool) or not isinstance(a, (int, float)) or not 0 <= a <= 90:
            raise ValueError(f"angle = {a!r} deg is outside the allowed range [0, 90]")
        c = self.confinement_mpa
        if isinstance(c, bool) or not isinstance(c, (int, float)) or math.isnan(c):
            raise ValueError(f"confinement = {c!r} must be a number in MPa")
        if c < 0:
            raise ValueError(f"confinement = {c!r} MPa is outside the allowed range [0, inf)")
        if self.test == "brazilian" and c != 0:
            raise ValueError("confinement must be 0 for a brazilian test (it has no "
                             f"confinement), got {c!r} MPa")
        if self.test == "ucs" and c != 0:
            raise ValueError(f"confinement must be 0 for a ucs test, got {c!r} MPa "
                             "(use --test triaxial)")
        if self.test == "triaxial" and not c > 0:
            raise ValueError("confinement must be > 0 MPa for a triaxial test "
                             f"(allowed range (0, inf)), got {c!r}")
        check_slenderness(self.slenderness, self.test)
        return self

    @property
    def standard(self):
        """Whether the point's specimen has the standard shape."""
        return self.slenderness == SLENDERNESS


def check_slenderness(value, test, field="slenderness"):
    """``value``, or ValueError naming ``field`` and the allowed range (the
    disc of a brazilian test has no slenderness of its own)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value):
        raise ValueError(f"{field} = {value!r} must be a number (specimen height / width)")
    if test == "brazilian" and value != SLENDERNESS:
        raise ValueError(f"{field} applies to the ucs and triaxial specimens only, got "
                         f"{value!r} for a brazilian disc")
    lo, hi = SLENDERNESS_RANGE
    if not lo <= value <= hi:
        raise ValueError(f"{field} = {value!r} is outside the allowed range [{lo:g}, {hi:g}] "
                         "(specimen height / width)")
    return value


def points_at(angle, confinements, tests):
    """The points of a grid at one angle, in the order a study runs them: the
    compression tests by confinement, then the Brazilian test."""
    out = [Point(compression_test(c), angle, float(c)) for c in confinements
           if compression_test(c) in tests]
    return out + ([Point("brazilian", angle)] if "brazilian" in tests else [])


def grid_problem(confinements, tests):
    """Why ``tests`` cannot run at ``confinements``, or None."""
    if "triaxial" in tests and not any(c > 0 for c in confinements):
        return "triaxial needs a confinement > 0 in confinements_mpa"
    if "ucs" in tests and 0.0 not in confinements:
        return "ucs needs confinement 0 in confinements_mpa"
    return None


def runnable_tests(confinements, tests):
    """``tests`` less those that no confinement of the grid can run."""
    return tuple(t for t in tests
                 if t == "brazilian" or any(compression_test(c) == t for c in confinements))


def default_boundary(test):
    """What holds sigma_3 unless a study says otherwise: a triaxial cell's
    membrane (docs/modelling.md, Boundaries); the other tests have none, and
    "walls" stands for that."""
    return "membrane" if test == "triaxial" else "walls"


@dataclass(frozen=True)
class TestSpec:
    """What one virtual test is: the inputs that fix its result."""
    __test__ = False          # not a pytest test class, despite the name
    test: str
    angle_deg: float
    confinement_mpa: float = 0.0
    packing: int = 0
    resolution: str = "quick"
    mica_thickness_mm: float = 6.0
    quartz_thickness_mm: float = 6.0
    platen_speed: float = Loading.platen_speed
    seed_base: int = 0
    radii_mm: tuple = PAPER_RADII_MM
    timestep_scale: float = 1.0
    brazilian_jaws: str = "flat"
    # "": the test's own (the membrane for a triaxial test, else walls)
    lateral_boundary: str = ""
    slenderness: float = SLENDERNESS

    def __post_init__(self):
        if not self.lateral_boundary:
            object.__setattr__(self, "lateral_boundary", default_boundary(self.test))

    @property
    def point(self):
        return Point(self.test, self.angle_deg, self.confinement_mpa, self.slenderness)

    def validate(self):
        """Checks for a spec built by hand (a study's specs are valid by
        construction); ValueError naming the field."""
        self.point.check()
        if not isinstance(self.packing, int) or self.packing < 0:
            raise ValueError(f"packing = {self.packing!r} must be a whole number >= 0")
        check_jaws(self.brazilian_jaws, "brazilian_jaws")
        if self.test != "brazilian" and self.brazilian_jaws != "flat":
            raise ValueError(f"brazilian_jaws applies to the brazilian test only, got "
                             f"{self.brazilian_jaws!r} for {self.test}")
        check_boundary(self.lateral_boundary, "lateral_boundary")
        if self.test != "triaxial" and self.lateral_boundary != "walls":
            raise ValueError(f"lateral_boundary applies to the triaxial test only, got "
                             f"{self.lateral_boundary!r} for {self.test}")
        get_resolution(self.resolution)
        for name in ("mica_thickness_mm", "quartz_thickness_mm"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} = {getattr(self, name)!r} must be > 0")
        return self

    @property
    def seed(self):
        return self.seed_base + self.packing
