"""One virtual test, end to end: packing -> bonded layered specimen -> test ->
properties. Inputs in user units (deg, MPa, mm); the record carries SI curves
and user-unit properties."""
from dataclasses import dataclass
import math

from dem_core import genesis
from dem_core.lab import Loading, biaxial, brazilian, ucs
from dem_core.lab.brazilian import check_jaws
from dem_core.model import Model
from dem_core.simulation import SimulationUnstable
from dem_core.specimen import Layering, build_specimen
from pipeline import properties as props
from pipeline.resolution import PAPER_RADII_MM, resolution as get_resolution

TESTS = ("ucs", "triaxial", "brazilian")
SPECIMEN_WIDTH = 0.054       # m
SPECIMEN_HEIGHT = 0.108      # m
DISC_DIAMETER = 0.054        # m
# A confined specimen keeps much of its strength after peak (friction), so the
# UCS rule (stop below 70 % of peak) would run it towards the strain limit; a
# 15 % drop already proves the peak passed and cuts a biaxial test by about a
# third. Peak, E_t50 and nu are measured before either stop.
TRIAXIAL_STOP_FRACTION = 0.85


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

    def validate(self):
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
        if not isinstance(self.packing, int) or self.packing < 0:
            raise ValueError(f"packing = {self.packing!r} must be a whole number >= 0")
        check_jaws(self.brazilian_jaws, "brazilian_jaws")
        if self.test != "brazilian" and self.brazilian_jaws != "flat":
            raise ValueError(f"brazilian_jaws applies to the brazilian test only, got "
                             f"{self.brazilian_jaws!r} for {self.test}")
        get_resolution(self.resolution)
        for name in ("mica_thickness_mm", "quartz_thickness_mm"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} = {getattr(self, name)!r} must be > 0")
        return self

    @property
    def seed(self):
        return self.seed_base + self.packing


def packing_key(spec):
    """What fixes a packing: shape, radii at this resolution, seed."""
    rmin, rmax = get_resolution(spec.resolution).radii(spec.radii_mm)
    return ("disc" if spec.test == "brazilian" else "rectangle", rmin, rmax, spec.seed)


def make_packing(spec):
    return make_packing_from_key(packing_key(spec))


def make_packing_from_key(key):
    shape, rmin, rmax, seed = key
    if shape == "disc":
        return genesis.disc(DISC_DIAMETER, rmin, rmax, seed=seed)
    return genesis.rectangle(SPECIMEN_WIDTH, SPECIMEN_HEIGHT, rmin, rmax, seed=seed)


def run(spec, material, packing=None, effects=None):
    """Run one virtual test. Returns (record dict, LabResult).

    ``effects`` ({name: {parameter: value}}, see dem_core.effects) are switched
    on in the specimen and the test. The record holds user-unit properties,
    crack counts and run statistics. SimulationUnstable propagates so that
    callers can record a failed point.
    """
    spec.validate()
    material.validate()
    model = Model.of(material, effects)
    packing = make_packing(spec) if packing is None else packing
    layering = Layering(spec.angle_deg, spec.mica_thickness_mm * 1e-3,
                        spec.quartz_thickness_mm * 1e-3)
    sim = build_specimen(packing, material, layering, model)
    settings = model.test_settings()
    loading = Loading(platen_speed=spec.platen_speed, timestep_scale=spec.timestep_scale)
    if spec.test == "ucs":
        res = ucs(sim, spec.angle_deg, loading, **settings)
    elif spec.test == "triaxial":
        res = biaxial(sim, spec.angle_deg, spec.confinement_mpa * 1e6,
                      Loading(platen_speed=spec.platen_speed, timestep_scale=spec.timestep_scale,
                              stop_fraction=TRIAXIAL_STOP_FRACTION), **settings)
    else:
        res = brazilian(sim, spec.angle_deg, packing.width,
                        Loading(platen_speed=spec.platen_speed, strain_limit=0.05,
                                timestep_scale=spec.timestep_scale),
                        jaws=spec.brazilian_jaws)
    return record(spec, res, packing), res


def record(spec, res, packing):
    h = res.history
    _, top = props.peak(h)
    rec = dict(test=spec.test, angle_deg=spec.angle_deg, confinement_mpa=spec.confinement_mpa,
               packing=spec.packing, resolution=spec.resolution, seed=spec.seed,
               n_particles=res.n_particles, n_contacts=res.n_contacts, steps=res.steps,
               dt=res.dt, wall_time_s=res.wall_time, stop_reason=res.stop_reason,
               porosity=packing.porosity)
    if spec.test == "brazilian":
        rec["tensile_strength_mpa"] = top / 1e6
    else:
        offset = spec.confinement_mpa * 1e6
        rec["peak_stress_mpa"] = top / 1e6
        rec["youngs_modulus_gpa"] = props.tangent_modulus(h, offset) / 1e9
        rec["poisson_ratio"] = props.poisson_ratio(h, offset)
        if "lateral_strain_central" in h:
            rec["poisson_ratio_central"] = props.poisson_ratio(h, offset,
                                                               "lateral_strain_central")
    rec["cracks"] = props.crack_counts(res.cracks)
    rec.update({k: v for k, v in res.info.items() if k != "platen_speed"})
    return rec


__all__ = ["TESTS", "TestSpec", "run", "make_packing", "make_packing_from_key", "packing_key", "SimulationUnstable"]
