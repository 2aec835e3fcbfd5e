"""Is the loading quasi-static? The quartz schist, calibrated at the chosen
resolution: its UCS, biaxial (6 MPa) and Brazilian results at several platen
speeds, per packing and angle, with the steps each test took. A speed is
quasi-static when slowing it down no longer moves the results beyond the
packing scatter.

Usage: python benchmarks/loading_rate.py [--speeds 0.01 0.02 0.04] [--angles 0 60]
       [--packings 0 1 2] [--cases ucs:0 triaxial:2] [--resolution quick]
       [--boundary walls|membrane] [--json out.json]
"""
import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from calibrated import require, run_jobs, study_and_material

CASES = ("ucs:0", "triaxial:6", "brazilian:0")


def _one(job):
    from dem_core.model import Model
    from pipeline.run.experiment import run
    resolution, test, conf, angle, packing, speed, boundary = job
    study, material = study_and_material(resolution)
    spec = replace(study.spec(test, angle, conf, packing), platen_speed=speed)
    if test == "triaxial" and boundary:
        spec = replace(spec, lateral_boundary=boundary)
    rec, _ = run(spec, Model.of(material))
    value = rec.get("tensile_strength_mpa", rec.get("peak_stress_mpa"))
    return dict(test=test, confinement=conf, angle=angle, packing=packing, speed=speed,
                strength_mpa=value, modulus_gpa=rec.get("youngs_modulus_gpa"),
                steps=rec["steps"], wall_s=rec["wall_time_s"], stop=rec["stop_reason"])


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--speeds", type=float, nargs="+", default=[0.01, 0.02, 0.04, 0.08])
    ap.add_argument("--angles", type=float, nargs="+", default=[0.0, 60.0])
    ap.add_argument("--packings", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--resolution", default="quick")
    ap.add_argument("--cases", nargs="+", default=list(CASES),
                    help="test:confinement_mpa, e.g. triaxial:2")
    ap.add_argument("--boundary", choices=("walls", "membrane"),
                    help="the biaxial test's lateral boundary (default: the study's)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json")
    args = ap.parse_args()
    require(args.resolution)
    cases = [(c.split(":")[0], float(c.split(":")[1])) for c in args.cases]
    jobs = [(args.resolution, t, c, a, p, s, args.boundary) for s in args.speeds
            for a in args.angles for p in args.packings for t, c in cases]
    rows = run_jobs(_one, jobs, args.workers, lambda row: (
        f"{row['test']:9s} {row['confinement']:3.0f} MPa {row['angle']:4.0f} deg "
        f"packing {row['packing']} speed {row['speed']:.3f} m/s: "
        f"{row['strength_mpa']:7.2f} MPa  E {row['modulus_gpa'] or 0:6.2f} GPa  "
        f"{row['steps']:7d} steps {row['wall_s']:6.1f} s {row['stop']}"))
    ref = min(args.speeds)
    print(f"\nchange against {ref} m/s, mean over packings and angles [%] "
          "(packing scatter: std over packings / mean)")
    for test, conf in cases:
        base = {(r["angle"], r["packing"]): r for r in rows
                if r["test"] == test and r["confinement"] == conf and r["speed"] == ref}
        scatter = np.mean([np.std([base[(a, p)]["strength_mpa"] for p in args.packings])
                           / np.mean([base[(a, p)]["strength_mpa"] for p in args.packings])
                           for a in args.angles]) * 100
        for s in args.speeds:
            these = [r for r in rows
                     if r["test"] == test and r["confinement"] == conf and r["speed"] == s]
            ds = [100 * (r["strength_mpa"] / base[(r["angle"], r["packing"])]["strength_mpa"]
                         - 1) for r in these]
            de = [100 * (r["modulus_gpa"] / base[(r["angle"], r["packing"])]["modulus_gpa"]
                         - 1) for r in these if r["modulus_gpa"]]
            steps = np.mean([r["steps"] for r in these])
            print(f"{test:9s} {conf:3.0f} MPa  {s:.3f} m/s: strength {np.mean(ds):+6.2f} "
                  f"(range {min(ds):+.1f}..{max(ds):+.1f}), E "
                  f"{np.mean(de) if de else 0:+6.2f}, mean steps {steps:8.0f}, "
                  f"packing scatter {scatter:.1f}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
