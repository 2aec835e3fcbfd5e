"""What to measure next, proven (pipeline.workflow.plan_proof): each case hides
an effect in measurements on a sparse design (replicate specimens on packings
the model has never seen); where the diagnosis cannot decide, the test it
recommends first is measured, added, and the measurements diagnosed again.

Writes <results>/<study>/<name>/ (default measure_next_proof): each case's
CSVs, proof.json and proof.md.

Usage: python benchmarks/measure_next_proof.py [STUDY] [--resolution quick]
       [--angles 0,30,90] [--confinements 0,4] [--tests ucs,triaxial,brazilian]
       [--packings 3] [--specimens 3] [--noise 0.03]
       [--case EFFECT:NAME=VALUE[,NAME=VALUE]] ... [--plan-runs] [--name measure_next_proof]
       [--out results]
"""
import json
import sys
import time
from dataclasses import replace

from proof_args import calibrated_model, design_of, parser

from pipeline.report.diagnosis_text import plan_text
from pipeline.run.scheduler import open_client
from pipeline.workflow.plan_proof import planned_case

CASES = ("weak_bedding:strength_ratio=0.8", "weak_bedding:strength_ratio=0.9",
         "weak_bedding:strength_ratio=0.95", "platen_friction:friction=0.25",
         "strength_scatter:cov=0.25")


def _case(text):
    name, _, params = text.partition(":")
    return name, {k: float(v) for k, v in (p.split("=") for p in params.split(","))}


def summary_markdown(cases, design, args):
    lines = ["# What to measure next, proven", "",
             f"{design.name}, {design.resolution} resolution, {design.packings} model "
             f"packings; measurements: {', '.join(design.tests)} at "
             f"{', '.join(f'{a:g}' for a in design.angles_deg)} deg, {args.specimens} "
             f"specimens per point on packings the model has never seen, {args.noise:g} "
             "relative noise.", "",
             "| hidden | verdict | recommended first (criterion) | s.e. of the leading size: "
             "expected / measured | hidden size's s.e. before -> after | verdict with it added "
             "| turned |", "|---|---|---|---|---|---|---|"]
    for c in cases:
        values = ", ".join(f"{k} = {v:g}" for k, v in c["values"].items())
        if "added" not in c:
            lines.append(f"| {c['hidden']} ({values}) | {c['verdict']} | - | - | - | - | - |")
            continue
        t = c["added"]
        lines.append(f"| {c['hidden']} ({values}) | {c['verdict']} | {plan_text(t)} "
                     f"({c['plan']['criterion']}) | {t['se_after']:.3g} / "
                     f"{c['se_after_measured']:.3g} (before {t['se_before']:.3g}) | "
                     f"{c['hidden_se'][0]:.3g} -> {c['hidden_se'][1]:.3g} | "
                     f"{c['verdict_after']} | {'yes' if c['turned'] else '**no**'} |")
    lines += ["", f"{sum(c['runs'] for c in cases)} virtual tests, "
              f"{sum(c['wall_s'] for c in cases) / 60:.1f} min."]
    return "\n".join(lines) + "\n"


def main():
    ap = parser(__doc__, [0, 30, 90], [0, 4], "ucs,triaxial,brazilian", 3)
    ap.add_argument("--specimens", type=int, default=3)
    ap.add_argument("--case", action="append", help="EFFECT:NAME=VALUE[,NAME=VALUE]")
    ap.add_argument("--plan-runs", action="store_true", help="recommend from sensitivities "
                    "run at the candidate tests (default: interpolated)")
    ap.add_argument("--name", default="measure_next_proof", help="the results subfolder "
                    "(default measure_next_proof)")
    args = ap.parse_args()
    study, design, base = design_of(args)
    folder = base / args.name
    client, cluster = open_client(args.workers)
    cases = []
    try:
        calibrated = calibrated_model(args, design, base, client)
        as_is = replace(calibrated, calibration=None)
        for text in args.case or CASES:
            hidden, values = _case(text)
            t0 = time.perf_counter()
            case = planned_case(as_is, calibrated, hidden, values, folder, base, client,
                                client.scheduler.address, noise=args.noise,
                                specimens=args.specimens, plan_runs=args.plan_runs,
                                log=lambda m: print(m, file=sys.stderr, flush=True))
            case["wall_s"] = time.perf_counter() - t0
            cases.append(case)
    finally:
        client.close()
        cluster.close()
    (folder / "proof.json").write_text(json.dumps(cases, indent=1, default=str))
    text = summary_markdown(cases, design, args)
    (folder / "proof.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
