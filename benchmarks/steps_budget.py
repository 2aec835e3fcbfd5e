"""Where a virtual test's steps go: the calibrated quartz schist at the chosen
resolution, one test per case, its steps split into the fast elastic stage
(until cracking starts), the slow stage up to the peak and the post-peak, with
the crack rate (cracks per bond per unit axial strain) at fractions of the peak
stress. Cracking runs through the whole slow stage, and the strength is
sensitive to the speed there (docs/modelling.md, Loading), so that stage cannot
run faster at the same physics.

"after drop" is what running the post-peak at the elastic speed-up from the
first record below 95 % of the peak would save; the peak and everything before
it would be unchanged.

Usage: python benchmarks/steps_budget.py [--resolution quick] [--packing 0]
       [--cases ucs:0:0 ucs:90:0 triaxial:45:4 brazilian:0:0] [--json out.json]
"""
import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from calibrated import require, study_and_material

CASES = ("ucs:0:0", "ucs:90:0", "triaxial:45:4", "brazilian:0:0")
FRACTIONS = (0.35, 0.5, 0.65, 0.8, 0.95, 1.0)
WINDOW = 10                 # records over which a crack rate is counted


def _one(job):
    from dem_core.lab import Loading
    from dem_core.model import Model
    from pipeline.run.experiment import run
    resolution, test, angle, conf, packing = job
    study, material = study_and_material(resolution)
    rec, res = run(study.spec(test, angle, conf, packing), Model.of(material))
    return dict(test=test, angle=angle, confinement=conf, packing=packing,
                **budget(res.history, res.n_contacts, Loading()))


def budget(h, bonds, loading):
    """The step budget of one test's history (see the module doc)."""
    s, e = h["axial_stress"], h["axial_strain"]
    cracks = h["cracks"].astype(float)
    step = h["step"] - h["step"][0] + loading.record_every
    k_peak = int(np.argmax(s))
    onset = int(np.argmax(cracks >= loading.onset_cracks(bonds)))
    rate = np.full(len(s), np.nan)
    de = e[WINDOW:] - e[:-WINDOW]
    rate[WINDOW // 2:len(s) - WINDOW + WINDOW // 2] = np.where(
        de > 0, (cracks[WINDOW:] - cracks[:-WINDOW]) / np.where(de > 0, de, 1.0) / bonds,
        np.nan)
    at = {}
    for f in FRACTIONS:
        k = k_peak if f == 1.0 else int(np.argmax(s >= f * s[k_peak]))
        at[f"{f:g}"] = float(rate[k])
    drop = k_peak + int(np.argmax(s[k_peak:] < 0.95 * s[k_peak]))
    after_drop = float((step[-1] - step[drop]) * (1.0 - 1.0 / loading.elastic_speedup))
    total = int(step[-1])
    return dict(steps=total, elastic=int(step[onset]), to_peak=int(step[k_peak] - step[onset]),
                post_peak=int(total - step[k_peak]), crack_rate=at,
                after_drop_saving=after_drop / total)


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolution", default="quick")
    ap.add_argument("--packing", type=int, default=0)
    ap.add_argument("--cases", nargs="+", default=list(CASES),
                    help="test:angle_deg:confinement_mpa")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json")
    args = ap.parse_args()
    require(args.resolution)
    jobs = [(args.resolution, c.split(":")[0], float(c.split(":")[1]), float(c.split(":")[2]),
             args.packing) for c in args.cases]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(_one, jobs))
    print(f"{args.resolution} resolution, packing {args.packing}")
    print("| test | steps | elastic stage | onset to peak | post-peak | crack rate at "
          + " / ".join(f"{f:g}" for f in FRACTIONS) + " of peak [1/bond/strain] | "
          "after drop saves |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        rates = " / ".join(f"{v:.0f}" for v in r["crack_rate"].values())
        print(f"| {r['test']} {r['angle']:g} deg {r['confinement']:g} MPa | {r['steps']} | "
              f"{r['elastic']} | {r['to_peak']} | {r['post_peak']} | {rates} | "
              f"{100 * r['after_drop_saving']:.0f} % |")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
