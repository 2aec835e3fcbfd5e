"""Does the model converge as its particles shrink? One physical material (the
quartz schist's calibration at ``--material`` resolution, paper by default) at
four particle sizes:

    tiny  (radii x 4), quick (x 2), paper (0.4-0.6 mm), fine (x 0.5, ~24,000 discs)

Parts (``--parts``):
- ``elastic``: Young's modulus (tangent at 50 % of the stress reached) at every
  layering angle, 3 packings, from a UCS test at the study's speed stopped in the
  elastic range (axial strain 2e-4; the cracks it made are counted);
- ``strength``: UCS and Brazilian strength at 0, 45 and 90 deg, 3 packings, at
  the ``--strength-resolutions`` (default quick, paper, fine; tiny's discs are a
  twentieth of the specimen's width). A fine UCS test takes about 8 x a paper one.

Targets: E(90)/E(0) at paper and fine within 5 % of each other and quick within
10 % of paper; UCS packing means at paper and fine within one packing standard
deviation. The summary says which are met, and checks the Brazilian strength's
packing means at paper and fine the same way.

Writes ``convergence.json`` (``e90_over_e0`` {resolution: value}, ``e_gpa``,
``ucs_mpa`` and ``brazilian_mpa`` {resolution: {angle: [mean, std]}}, the
targets and checks), ``convergence.csv`` (every test) and ``convergence.png`` (each
property against the mean radius, packing spread as bars) to ``--out``.

``--interface-bonds mica_mica`` (or ``quartz_quartz``) gives the bonds across
the band boundary that mineral's tensile strength and cohesion, a control: the
difference from the material as calibrated is what the weak boundary rows
cost at each size (write it to its own ``--out``). ``--fracture-energy G`` gives
every bond the fracture energy G [J/m2], another control: a bond softens past its
strength and dissipates G per unit area at every size, where a brittle bond's
sigma_b^2 / (2 k_n) halves with the radius. ``--strength-angles`` and
``--strength-tests`` restrict the strength part.

Each finished test is also written to ``convergence.partial.csv`` in ``--out`` at
once (removed when the run ends), so the tests of a stopped run are not lost:
``--merge`` them into the next.

``--merge CSV`` adds the tests of an earlier run (this run's win where both
have a test, and the last file's where merged files share one), so a costly
part can run on its own: ``--resolutions fine --parts strength --merge
results/quartz_schist/convergence.csv``. With ``--resolutions`` and nothing
after it, the earlier tests are only summarised.

Usage: python benchmarks/convergence.py [--resolutions tiny quick paper fine]
       [--strength-resolutions quick paper fine] [--parts elastic strength]
       [--strength-angles 0 45 90] [--strength-tests ucs brazilian] [--packings 3]
       [--material paper]
       [--interface-bonds mica_mica] [--fracture-energy J_PER_M2] [--merge CSV]
       [--out results/quartz_schist] [--json]
"""
import argparse
import csv
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
import json
from pathlib import Path

from calibrated import RESULTS, require, study_and_material, with_fracture_energy
from convergence_summary import figure, summarise

ANGLES = (0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0)
STRENGTH_ANGLES = (0.0, 45.0, 90.0)
STRENGTH_TESTS = ("ucs", "brazilian")
# resolution -> (preset the radii scale from, factor on the paper's radii)
RESOLUTIONS = {"tiny": ("tiny", 1.0), "quick": ("quick", 1.0), "paper": ("paper", 1.0),
               "fine": ("paper", 0.5)}
ELASTIC_STRAIN = 2e-4
# rough cost of a test at each size, so the longest start first
COST = {"tiny": 1, "quick": 4, "paper": 30, "fine": 250}


def _spec(study, name, test, angle, packing):
    preset, factor = RESOLUTIONS[name]
    spec = study.with_resolution(preset).spec(test, angle, 0.0, packing)
    return replace(spec, radii_mm=tuple(factor * r for r in spec.radii_mm))


def _one(job):
    from dem_core.lab import Loading, ucs
    from dem_core.model import Model
    from dem_core.specimen import Layering, build_specimen
    from pipeline.run import experiment
    from pipeline.run.packings import packing
    from pipeline.run.properties import tangent_modulus
    part, name, test, angle, k, calibration, variant = job
    study, material = study_and_material(calibration)
    material = _variant(material, *variant)
    spec = _spec(study, name, test, angle, k)
    model = Model.of(material)
    pk = packing(experiment.packing_key(spec))
    row = dict(part=part, resolution=name, test=test, angle=angle, packing=k,
               discs=len(pk.rad), mean_radius_mm=1e3 * float(pk.rad.mean()))
    if part == "elastic":
        sim = build_specimen(pk, material, Layering(angle, spec.mica_thickness_mm * 1e-3,
                                                    spec.quartz_thickness_mm * 1e-3), model)
        # the study's speed without the elastic-stage speed-up, sampled finely
        # enough for the ISRM window at every size
        res = ucs(sim, angle, Loading(platen_speed=spec.platen_speed, elastic_speedup=1.0,
                                      record_every=20, strain_limit=ELASTIC_STRAIN))
        return dict(row, value=tangent_modulus(res.history) / 1e9, units="GPa",
                    cracks=len(res.cracks["mode"]), steps=res.steps)
    rec, _ = experiment.run(spec, model, pk)
    value = rec.get("tensile_strength_mpa", rec.get("peak_stress_mpa"))
    return dict(row, value=value, units="MPa", cracks=rec["cracks"]["total"],
                steps=rec["steps"], platen_failure=(test == "brazilian"
                                                    and rec["central_cracks_at_peak"] == 0))


def _variant(material, interface_bonds=None, fracture_energy=None):
    """The controls' changes to the calibrated material: the band boundary's
    bonds with a mineral's strengths, every bond's fracture energy [J/m2]."""
    if interface_bonds:
        own = getattr(material, interface_bonds)
        material = replace(material, mica_quartz=replace(
            material.mica_quartz, tensile_strength=own.tensile_strength, cohesion=own.cohesion))
    if fracture_energy is not None:
        material = with_fracture_energy(material, fracture_energy)
    return material


def _jobs(resolutions, strength_resolutions, parts, packings, calibration,
          strength_angles=STRENGTH_ANGLES, variant=(None, None),
          strength_tests=STRENGTH_TESTS):
    jobs = []
    for name in resolutions:
        if "elastic" in parts:
            jobs += [("elastic", name, "ucs", a, k, calibration, variant)
                     for a in ANGLES for k in range(packings)]
        if "strength" in parts and name in strength_resolutions:
            jobs += [("strength", name, t, a, k, calibration, variant)
                     for t in strength_tests for a in strength_angles
                     for k in range(packings)]
    return sorted(jobs, key=lambda j: -COST[j[1]])


def _key(row):
    return tuple(row[k] for k in ("part", "resolution", "test", "angle", "packing"))


def _write_rows(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=sorted({k for r in rows for k in r}))
        w.writeheader()
        w.writerows(rows)


def _read(path):
    """The tests of an earlier run's convergence.csv, typed as this run's."""
    types = dict(angle=float, packing=int, discs=int, mean_radius_mm=float, value=float,
                 cracks=int, steps=int, platen_failure=lambda v: v == "True")
    with open(path, newline="") as f:
        return [{k: types.get(k, str)(v) for k, v in r.items() if v != ""}
                for r in csv.DictReader(f)]


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolutions", nargs="*", choices=list(RESOLUTIONS),
                    default=list(RESOLUTIONS))
    ap.add_argument("--strength-resolutions", nargs="+", choices=list(RESOLUTIONS)[1:],
                    default=["quick", "paper", "fine"])
    ap.add_argument("--parts", nargs="+", choices=("elastic", "strength"),
                    default=["elastic", "strength"])
    ap.add_argument("--strength-angles", nargs="+", type=float, default=list(STRENGTH_ANGLES))
    ap.add_argument("--strength-tests", nargs="+", choices=STRENGTH_TESTS,
                    default=list(STRENGTH_TESTS))
    ap.add_argument("--packings", type=int, default=3)
    ap.add_argument("--material", choices=("quick", "paper"), default="paper",
                    help="whose saved calibration is the one material (its runs in --merge "
                    "files must be of the same)")
    ap.add_argument("--interface-bonds", choices=("mica_mica", "quartz_quartz"),
                    help="a control: the bonds across the band boundary with this mineral's "
                    "tensile strength and cohesion")
    ap.add_argument("--fracture-energy", type=float, metavar="J_PER_M2",
                    help="a control: every family's bond fracture energy [J/m2] (0: brittle)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--merge", nargs="+", default=[], help="convergence.csv of earlier runs")
    ap.add_argument("--out", default=str(RESULTS), help="folder for the json, csv and png")
    ap.add_argument("--json", action="store_true", help="print the summary as JSON only")
    args = ap.parse_args()
    bad = [a for a in args.strength_angles if not 0.0 <= a <= 90.0]
    if bad:
        ap.error(f"--strength-angles: {bad[0]:g} is outside the allowed range [0, 90] deg")
    if args.fracture_energy is not None and not 0.0 <= args.fracture_energy <= 1e6:
        ap.error(f"--fracture-energy: {args.fracture_energy:g} J/m2 is outside the allowed "
                 "range [0, 1e6]")
    require(args.material)
    # a test in several merged files counts once (the last file's)
    rows = list({_key(r): r for path in args.merge for r in _read(path)}.values())
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    partial = out / "convergence.partial.csv"
    jobs = _jobs(args.resolutions, args.strength_resolutions, args.parts, args.packings,
                 args.material, args.strength_angles,
                 (args.interface_bonds, args.fracture_energy), args.strength_tests)
    if not jobs and not rows:
        ap.error("nothing to run or summarise: --resolutions names none that --parts and "
                 "--strength-resolutions select, and there is no --merge")
    with ProcessPoolExecutor(args.workers) as pool:
        for r in pool.map(_one, jobs):
            rows = [q for q in rows if _key(q) != _key(r)] + [r]
            _write_rows(partial, rows)
            if not args.json:
                print(f"{r['part']:8s} {r['resolution']:5s} {r['test']:9s} {r['angle']:4.0f} "
                      f"deg packing {r['packing']}: {r['value']:8.2f} {r['units']} "
                      f"({r['discs']} discs, {r['cracks']} cracks, {r['steps']} steps)",
                      flush=True)
    summary = summarise(rows, args.material, args.interface_bonds, args.fracture_energy)
    (out / "convergence.json").write_text(json.dumps(summary, indent=1) + "\n")
    _write_rows(out / "convergence.csv", rows)
    partial.unlink(missing_ok=True)
    from pipeline.report.canvas import save
    save(figure(summary), out / "convergence.png")
    if args.json:
        print(json.dumps(summary))
        return
    for name, value in summary["e90_over_e0"].items():
        print(f"E(90)/E(0) {name:5s}: {value:.3f}")
    for target, met in {**summary["targets"], **summary["checks"]}.items():
        print(f"{'met' if met else 'NOT met'}: {target}")


if __name__ == "__main__":
    main()
