"""Rigid servo walls or a membrane on the sides of the biaxial test?

The quartz schist, calibrated at the chosen resolution, with weak bedding
planes on (the case where the boundary should matter: a specimen that wants
to slide along its layers), in biaxial tests at several angles and
confinements on several packings, once with each lateral boundary. Per angle
and confinement: the peak with each boundary (mean over packings), the paired
difference membrane - walls (mean +- standard error over packings), and the
Mohr-Coulomb cohesion and friction angle each boundary gives; also how well
sigma_3 held, the steps and how the specimen failed (share of shear cracks,
share of cracks on the layer interfaces).

Usage: python benchmarks/lateral_boundary.py [--angles 0 30 45 60 90]
       [--confinements 2 4 6] [--packings 0 1 2] [--resolution quick]
       [--csv FILE] [--json]
"""
import argparse
from dataclasses import replace
import json

import numpy as np

from calibrated import require, run_jobs, study_and_material, write_rows

BOUNDARIES = ("walls", "membrane")
WEAK_BEDDING = {"weak_bedding": {"strength_ratio": 0.5, "joint_friction": 0.4}}


def _one(job):
    from dem_core.model import Model
    from pipeline.run.experiment import run
    resolution, boundary, angle, conf, packing = job
    study, material = study_and_material(resolution)
    spec = replace(study.spec("triaxial", angle, conf, packing), lateral_boundary=boundary)
    rec, res = run(spec, Model.of(material, WEAK_BEDDING))
    mode, family = res.cracks["mode"], res.cracks["family"]
    upto = res.cracks["step"] <= res.history["step"][res.peak_index]
    return dict(boundary=boundary, angle=angle, confinement=conf, packing=packing,
                peak_mpa=rec["peak_stress_mpa"], modulus_gpa=rec["youngs_modulus_gpa"],
                confinement_error=rec["confinement_error_to_peak"], steps=rec["steps"],
                cracks_at_peak=int(upto.sum()),
                shear_share=float(np.mean(mode[upto] == 2)) if upto.any() else 0.0,
                interface_share=float(np.mean(family[upto] == 2)) if upto.any() else 0.0,
                wall_s=rec["wall_time_s"], stop=rec["stop_reason"])


def summary(rows, angles, confinements, packings):
    from pipeline.spec.envelope import mohr_coulomb
    out = []
    for angle in angles:
        mean = {}
        for conf in confinements:
            peak = {(r["boundary"], r["packing"]): r["peak_mpa"] for r in rows
                    if r["angle"] == angle and r["confinement"] == conf}
            diff = [100 * (peak[("membrane", p)] / peak[("walls", p)] - 1) for p in packings]
            for b in BOUNDARIES:
                mean[(b, conf)] = np.mean([peak[(b, p)] for p in packings])
            out.append(dict(angle=angle, confinement=conf,
                            walls_mpa=mean[("walls", conf)],
                            membrane_mpa=mean[("membrane", conf)],
                            diff_pct=float(np.mean(diff)),
                            diff_se_pct=float(np.std(diff, ddof=1) / np.sqrt(len(diff)))
                            if len(diff) > 1 else float("nan")))
        if len(confinements) > 1:
            for b in BOUNDARIES:
                c, phi, _, _ = mohr_coulomb(confinements,
                                            [mean[(b, s)] for s in confinements])
                out.append(dict(angle=angle, boundary=b, cohesion_mpa=c, friction_deg=phi))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--angles", type=float, nargs="+", default=[0.0, 30.0, 45.0, 60.0, 90.0])
    ap.add_argument("--confinements", type=float, nargs="+", default=[2.0, 4.0, 6.0])
    ap.add_argument("--packings", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--resolution", default="quick")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--csv", help="write every test's row here")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    require(args.resolution)
    jobs = [(args.resolution, b, a, c, p) for a in args.angles for c in args.confinements
            for p in args.packings for b in BOUNDARIES]
    rows = run_jobs(_one, jobs, args.workers, lambda r: (
        f"{r['boundary']:>8} {r['angle']:4.0f} deg {r['confinement']:3.0f} MPa "
        f"packing {r['packing']}: peak {r['peak_mpa']:7.2f} MPa, E "
        f"{r['modulus_gpa']:6.2f} GPa, sigma_3 within "
        f"{100 * r['confinement_error']:.2f} %, {r['cracks_at_peak']} cracks at peak "
        f"({100 * r['shear_share']:.0f} % shear, {100 * r['interface_share']:.0f} % "
        f"on interfaces), {r['steps']} steps, {r['wall_s']:.1f} s"))
    if args.csv:
        write_rows(rows, args.csv)
    table = summary(rows, args.angles, args.confinements, args.packings)
    print("\nangle  sigma_3   walls  membrane   membrane - walls (paired, mean +- s.e.)")
    for t in table:
        if "diff_pct" in t:
            print(f"{t['angle']:4.0f}  {t['confinement']:4.0f} MPa  {t['walls_mpa']:7.2f} "
                  f"{t['membrane_mpa']:8.2f}   {t['diff_pct']:+6.1f} +- {t['diff_se_pct']:.1f} %")
        else:
            print(f"{t['angle']:4.0f}  {t['boundary']:>8}: c = {t['cohesion_mpa']:.2f} MPa, "
                  f"phi = {t['friction_deg']:.1f} deg")
    if args.json:
        print(json.dumps(dict(resolution=args.resolution, effects=WEAK_BEDDING, rows=rows,
                              summary=table)))


if __name__ == "__main__":
    main()
