"""Bit-for-bit fingerprints of six quick virtual tests (calibrated quartz schist:
UCS, biaxial, Brazilian with curved jaws, two with effects that reach the
smooth-joint, platen-friction and strength-scatter code, and a Brazilian test whose
bonds carry a fracture energy, for the softening bond law), with their wall times.

A change meant to make the engine faster without changing its physics must
leave every fingerprint as it was: save them before the change, compare after.

Usage: python benchmarks/fingerprint.py [--save FILE | --against FILE]
Exit 1 when --against finds a fingerprint that differs.
"""
import argparse
import hashlib
import json
import os
import sys

from calibrated import require, study_and_material, with_fracture_energy

# (test, angle [deg], confinement [MPa], effects, every bond's fracture energy [J/m2])
CASES = (("ucs", 30.0, 0.0, None, None),
         ("triaxial", 60.0, 4.0, None, None),
         ("brazilian", 45.0, 0.0, None, None),
         ("ucs", 45.0, 0.0, {"weak_bedding": {"strength_ratio": 0.5, "joint_friction": 0.4},
                             "platen_friction": {"friction": 0.3}}, None),
         ("triaxial", 15.0, 2.0, {"strength_scatter": {"cov": 0.3}}, None),
         ("brazilian", 0.0, 0.0, None, 30.0))


def fingerprints():
    from dem_core.model import Model
    from pipeline.run import experiment as vt
    study, material = study_and_material("quick")
    out = {}
    for test, angle, conf, effects, gf in CASES:
        mat = material if gf is None else with_fracture_energy(material, gf)
        rec, res = vt.run(study.spec(test, angle, conf), Model.of(mat, effects))
        digest = hashlib.sha256(res.final["pos"].tobytes()
                                + res.history["axial_stress"].tobytes()).hexdigest()[:16]
        name = (f"{test} {angle:g} deg {conf:g} MPa"
                + (" + " + ", ".join(effects) if effects else "")
                + (f" + G_f {gf:g} J/m2" if gf is not None else ""))
        out[name] = dict(fingerprint=digest, steps=rec["steps"],
                         wall_time_s=round(rec["wall_time_s"], 2),
                         particle_steps_per_s=rec["n_particles"] * rec["steps"]
                         / rec["wall_time_s"])
        print(f"{name}: {digest}, {rec['steps']} steps, {rec['wall_time_s']:.2f} s, "
              f"{out[name]['particle_steps_per_s']:.3e} particle-steps/s", flush=True)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    group = ap.add_mutually_exclusive_group()
    group.add_argument("--save", help="write the fingerprints to this JSON file")
    group.add_argument("--against", help="compare with fingerprints saved earlier")
    args = ap.parse_args()
    if args.against and not os.path.isfile(args.against):
        sys.stderr.write(f"error: --against {args.against}: no such file (make one with --save)\n")
        sys.exit(2)
    require("quick")
    now = fingerprints()
    if args.save:
        with open(args.save, "w") as f:
            json.dump(now, f, indent=1)
    if args.against:
        with open(args.against) as f:
            then = json.load(f)
        changed = [k for k in then if now.get(k, {}).get("fingerprint")
                   != then[k]["fingerprint"]]
        for k in changed:
            print(f"changed: {k}")
        print("identical" if not changed else f"{len(changed)} of {len(then)} changed")
        sys.exit(1 if changed else 0)


if __name__ == "__main__":
    main()
