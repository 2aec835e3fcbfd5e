"""One virtual test, end to end: packing -> bonded layered specimen -> test ->
properties. The spec is in user units (deg, MPa, mm) and the model in SI; the
record carries SI curves and user-unit properties."""
from dem_core import genesis
from dem_core.lab import Loading, biaxial, brazilian, ucs
from dem_core.simulation import SimulationUnstable
from dem_core.specimen import Layering, build_specimen
from pipeline.run import properties as props
from pipeline.spec.quantities import RECORD_KEYS
from pipeline.spec.resolution import resolution as get_resolution

SPECIMEN_WIDTH = 0.054       # m; the height is the spec's slenderness times this
DISC_DIAMETER = 0.054        # m
# A confined specimen keeps much of its strength after peak (friction), so the
# UCS rule (stop below 70 % of peak) would run it towards the strain limit; a
# 15 % drop already proves the peak passed and cuts a biaxial test by about a
# third. Peak, E_t50 and nu are measured before either stop.
TRIAXIAL_STOP_FRACTION = 0.85


def packing_key(spec):
    """What fixes a packing: shape, radii at this resolution, seed, and the
    size [m]: the rectangle's height, the disc's diameter."""
    rmin, rmax = get_resolution(spec.resolution).radii(spec.radii_mm)
    if spec.test == "brazilian":
        return ("disc", rmin, rmax, spec.seed, DISC_DIAMETER)
    return ("rectangle", rmin, rmax, spec.seed, spec.slenderness * SPECIMEN_WIDTH)


def make_packing(spec):
    return make_packing_from_key(packing_key(spec))


def make_packing_from_key(key):
    shape, rmin, rmax, seed, size = key
    if shape == "disc":
        return genesis.disc(size, rmin, rmax, seed=seed)
    return genesis.rectangle(SPECIMEN_WIDTH, size, rmin, rmax, seed=seed)


def run(spec, model, packing=None):
    """Run one virtual test of ``model`` (a dem_core Model: SI material and
    the effects switched on). Returns (record dict, LabResult).

    The record holds user-unit properties, crack counts and run statistics.
    SimulationUnstable propagates so that callers can record a failed point.
    """
    material = model.material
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
                              stop_fraction=TRIAXIAL_STOP_FRACTION),
                      boundary=spec.lateral_boundary, **settings)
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
        rec[RECORD_KEYS["tensile_strength"]] = top / 1e6
    else:
        offset = spec.confinement_mpa * 1e6
        rec[RECORD_KEYS["peak_stress"]] = top / 1e6
        rec[RECORD_KEYS["youngs_modulus"]] = props.tangent_modulus(h, offset) / 1e9
        rec[RECORD_KEYS["poisson_ratio"]] = props.poisson_ratio(h, offset)
        rec[RECORD_KEYS["crack_initiation_stress"]] = props.crack_initiation_stress(h) / 1e6
        rec[RECORD_KEYS["crack_damage_stress"]] = props.crack_damage_stress(h) / 1e6
    rec["cracks"] = props.crack_counts(res.cracks)
    rec.update({k: v for k, v in res.info.items() if k != "platen_speed"})
    return rec


__all__ = ["run", "make_packing", "make_packing_from_key", "packing_key", "SimulationUnstable"]
