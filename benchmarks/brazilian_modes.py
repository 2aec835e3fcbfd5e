"""How the calibrated quartz schist's Brazilian discs break: at every angle and
packing, the Brazilian strength and the central cracks at the peak load (none:
the disc broke from a platen contact, so the peak is a contact strength).

Usage: python benchmarks/brazilian_modes.py [--resolution paper] [--angles 0 45 90]
       [--packings 3] [--jaws flat|curved] [--csv out.csv]

--jaws runs the calibrated material with other platens than the study's, to
measure what the ISRM curved jaws change.
"""
import argparse
import dataclasses
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from calibrated import require, study_and_material


def _one(job):
    from dem_core.model import Model
    from pipeline.run.experiment import run
    resolution, angle, packing, jaws = job
    study, material = study_and_material(resolution)
    spec = study.spec("brazilian", angle, 0.0, packing)
    rec, _ = run(dataclasses.replace(spec, brazilian_jaws=jaws or spec.brazilian_jaws),
                 Model.of(material))
    return dict(angle_deg=angle, packing=packing, tensile_strength_mpa=rec["tensile_strength_mpa"],
                central_cracks_at_peak=rec["central_cracks_at_peak"],
                cracks=rec["cracks"]["total"], steps=rec["steps"],
                wall_time_s=rec["wall_time_s"])


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--resolution", default="paper")
    ap.add_argument("--angles", type=float, nargs="+",
                    default=[0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0])
    ap.add_argument("--packings", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--jaws", choices=("flat", "curved"), help="default: the study's")
    ap.add_argument("--csv")
    args = ap.parse_args()
    require(args.resolution)
    jobs = [(args.resolution, a, p, args.jaws) for a in args.angles for p in range(args.packings)]
    rows = []
    with ProcessPoolExecutor(args.workers) as pool:
        for row in pool.map(_one, jobs):
            rows.append(row)
            mode = "split" if row["central_cracks_at_peak"] else "broke at a platen"
            print(f"{row['angle_deg']:4.0f} deg packing {row['packing']}: "
                  f"{row['tensile_strength_mpa']:5.2f} MPa, {row['central_cracks_at_peak']:3d} "
                  f"central cracks at the peak ({mode}), {row['steps']} steps, "
                  f"{row['wall_time_s']:.0f} s", flush=True)
    platen = [r for r in rows if r["central_cracks_at_peak"] == 0]
    print(f"\n{len(platen)} of {len(rows)} discs broke at a platen before splitting")
    if args.csv:
        keys = list(rows[0])
        Path(args.csv).write_text("\n".join([",".join(keys)] + [
            ",".join(f"{r[k]:.4g}" if isinstance(r[k], float) else str(r[k]) for k in keys)
            for r in rows]) + "\n")


if __name__ == "__main__":
    main()
