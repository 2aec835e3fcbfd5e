"""Wall time of one virtual UCS test at each resolution (median of several
packings), with the steps it took. A rock near the lab's stiffness is used, since
the timestep (and so the step count) scales with 1/sqrt(E*).

Usage: python benchmarks/lab_timing.py [--resolutions quick paper] [--repeats 3] [--json]
"""
import argparse
import json
import statistics

from dem_core.model import Model
from pipeline.run import experiment as vt
from pipeline.spec.points import TestSpec
from pipeline.spec.microparameters import to_material

BONDS = dict(tensile_strength_mpa=12.0, cohesion_mpa=60.0, friction_angle_deg=30.0,
             friction=0.5, bonded_fraction=0.9)
ROCK = {fam: dict(BONDS, emod_gpa=40.0, kratio=2.0) for fam in ("mica_mica", "quartz_quartz")}
# the same mineral throughout: the interface adds no compliance of its own
ROCK["mica_quartz"] = dict(BONDS, normal_stiffness_gpa_per_m=float("inf"),
                           shear_stiffness_gpa_per_m=float("inf"))
ROCK["installation_gap_ratio"] = 0.1


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--resolutions", nargs="+", default=["quick", "paper"])
    ap.add_argument("--test", default="ucs")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    model = Model.of(to_material(ROCK))
    vt.run(TestSpec(args.test, 0.0, resolution="tiny",
                    confinement_mpa=4.0 if args.test == "triaxial" else 0.0), model)
    out = {}
    for res in args.resolutions:
        runs = []
        for k in range(args.repeats):
            spec = TestSpec(args.test, 0.0, packing=k, resolution=res,
                            confinement_mpa=4.0 if args.test == "triaxial" else 0.0)
            packing = vt.make_packing(spec)
            rec, _ = vt.run(spec, model, packing)
            runs.append(rec)
            print(f"{res} packing {k}: {rec['n_particles']} discs, {rec['steps']} steps, "
                  f"{rec['wall_time_s']:.1f} s, peak {rec.get('peak_stress_mpa', 0):.1f} MPa",
                  flush=True)
        out[res] = dict(median_wall_time_s=statistics.median(r["wall_time_s"] for r in runs),
                        median_steps=statistics.median(r["steps"] for r in runs),
                        particles=runs[0]["n_particles"],
                        particle_steps_per_s=statistics.median(
                            r["n_particles"] * r["steps"] / r["wall_time_s"] for r in runs))
        print(f"{res}: median {out[res]['median_wall_time_s']:.1f} s, "
              f"{out[res]['median_steps']:.0f} steps", flush=True)
    if args.json:
        print(json.dumps(out))


if __name__ == "__main__":
    main()
