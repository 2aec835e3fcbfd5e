"""Is weak_bedding continuous at its off-value? The calibrated quartz schist at
the chosen resolution, without the effect and with it at strength ratios close
to 1 and well below, in UCS at several angles and the Brazilian test: an effect
the diagnosis can size must change the results little when its parameter moves
little from the off-value (the loop's signatures are linear in it).

``--smooth-within D`` sets the largest angle [deg] between a layer-crossing
contact's centre line and the layering normal at which the contact becomes a
smooth joint (the effect's SMOOTH_WITHIN_DEG), to see how much of the change
the smooth joints make (0: none, the crossing contacts stay flat joints).

``--joint-friction`` sets the bedding plane's sliding friction (default: the
effect's own default).

Usage: python benchmarks/weak_bedding_continuity.py [--resolution quick]
       [--ratios 0.99 0.3] [--smooth-within 60 30 0] [--joint-friction 0.5]
       [--packing 0] [--json out.json]
"""
import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from calibrated import require, study_and_material
from dem_core.effects import WeakBedding

CASES = (("ucs", 0.0), ("ucs", 60.0), ("ucs", 90.0), ("brazilian", 0.0))


def _one(job):
    from dem_core.model import Model
    from pipeline.run.experiment import run
    resolution, test, angle, packing, ratio, within, friction = job
    study, material = study_and_material(resolution)
    effects = {}
    if ratio is not None:
        WeakBedding.SMOOTH_WITHIN_DEG = within
        effects = {"weak_bedding": {"strength_ratio": ratio, "joint_friction": friction}}
    rec, _ = run(study.spec(test, angle, 0.0, packing), Model.of(material, effects))
    return dict(test=test, angle=angle, packing=packing, strength_ratio=ratio,
                smooth_within_deg=within,
                strength_mpa=rec.get("peak_stress_mpa", rec.get("tensile_strength_mpa")),
                modulus_gpa=rec.get("youngs_modulus_gpa"))


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolution", default="quick")
    ap.add_argument("--ratios", type=float, nargs="+", default=[0.99, 0.3])
    ap.add_argument("--smooth-within", type=float, nargs="+", default=[60.0, 30.0, 0.0])
    ap.add_argument("--joint-friction", type=float,
                    default=WeakBedding.parameters[1].default)
    ap.add_argument("--packing", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json")
    args = ap.parse_args()
    require(args.resolution)
    jobs = [(args.resolution, t, a, args.packing, None, None, None) for t, a in CASES]
    jobs += [(args.resolution, t, a, args.packing, r, w, args.joint_friction)
             for w in args.smooth_within
             for r in args.ratios for t, a in CASES]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(_one, jobs))
    base = {(r["test"], r["angle"]): r["strength_mpa"] for r in rows
            if r["strength_ratio"] is None}
    print(f"{args.resolution} resolution, packing {args.packing}, joint friction "
          f"{args.joint_friction:g}: strength [MPa] (change against the model without the "
          "effect)")
    print("| setting | " + " | ".join(f"{t} {a:g} deg" for t, a in CASES) + " |")
    print("|---|" + "---|" * len(CASES))
    print("| without the effect | " + " | ".join(f"{base[c]:.1f}" for c in CASES) + " |")
    for w in args.smooth_within:
        for ratio in args.ratios:
            got = {(r["test"], r["angle"]): r["strength_mpa"] for r in rows
                   if r["strength_ratio"] == ratio and r["smooth_within_deg"] == w}
            print(f"| strength_ratio {ratio:g}, smooth within {w:g} deg | " + " | ".join(
                f"{got[c]:.1f} ({100 * (got[c] / base[c] - 1):+.0f} %)" for c in CASES) + " |")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
