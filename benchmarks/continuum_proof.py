"""The diagnosis loop on measurements from continuum theory (pipeline.workflow.
continuum), not from the engine: each set written, diagnosed against the
calibrated model and improved with the top-ranked effect; its verdict set
against the one the theory implies.

Writes <results>/<study>/continuum_proof/: each set's CSV, its diagnosis report
folder, proof.json and proof.md.

Usage: python benchmarks/continuum_proof.py [STUDY] [--resolution quick]
       [--packings 2] [--noise 0.03] [--seed 0] [--out results]
"""
import json
import sys
import time

from proof_args import calibrated_model, parser

from pipeline.loop.diagnose import diagnose
from pipeline.loop.improve import improve
from pipeline.report.diagnosis import write_diagnosis_report, write_improve_report
from pipeline.report.diagnosis_text import fitted_text, sizes_text
from pipeline.run.scheduler import open_client
from pipeline.spec.measurements import load_measurements
from pipeline.spec.study import load_study
from pipeline.workflow.continuum import ANGLES, continuum_sets, write_set
from pipeline.workflow.study import output_dir


def lab_values(study):
    """{(test, confinement, quantity): value} of the calibration's lab file."""
    return {(m.test, m.confinement_mpa, m.quantity): m.value
            for m in load_measurements(study.calibration["measurements"])}


def run_set(s, calibrated, client, folder, noise, seed):
    csv = write_set(s, folder, noise, seed)
    measured = load_measurements(csv)
    t0 = time.perf_counter()
    diag = diagnose(calibrated, measured, client, folder.parent / "tasks", progress=True)
    top = diag["ranking"][0]
    imp = improve(calibrated, measured, top["effect"], client, folder.parent / "tasks",
                  diagnosis=diag, progress=True)
    wall = time.perf_counter() - t0
    write_diagnosis_report(diag, folder / s["name"], csv.name, calibrated)
    write_improve_report(imp, folder / s["name"])
    expected = next(r for r in diag["ranking"] if r["effect"] == s["expected"])
    return dict(name=s["name"], theory=s["theory"], expected=s["expected"],
                verdict=diag["verdict"]["verdict"],
                p_lack_of_fit=diag["verdict"]["p_lack_of_fit"], points=len(diag["points"]),
                top=top["effect"], top_verdict=top["verdict"], top_sizes=sizes_text(top),
                expected_rank=1 + [r["effect"] for r in diag["ranking"]].index(s["expected"]),
                expected_verdict=expected["verdict"], expected_sizes=sizes_text(expected),
                ranking=[(r["effect"], r["score"], r["p_value"], r["verdict"])
                         for r in diag["ranking"]],
                improved=fitted_text(imp), kept_start=imp["kept_start"],
                rmse_before=imp["weighted_rmse_before"],
                rmse_after=imp["weighted_rmse_after"],
                got_expected=diag["verdict"]["verdict"] == f"missing effect: {s['expected']}",
                runs=diag["runs_computed"] + imp["runs_computed"],
                tests=sum(r["runs_computed"] + r["runs_cached"] for r in (diag, imp)), wall_s=wall)


def summary_markdown(cases, design, noise):
    lines = ["# The loop on continuum-theory measurements", "",
             f"Model: {design.name}, {design.resolution} resolution, {design.packings} "
             f"packings; {noise:g} relative noise. Each set is made by a published theory, "
             "not by the engine (pipeline/workflow/continuum.py).", "",
             "| set | expected | verdict | expected effect ranked | its sizes | "
             "weighted RMSE before -> after improve (top effect) | loop tests (run now) | "
             "loop wall |",
             "|---|---|---|---|---|---|---|---|"]
    for c in cases:
        lines.append(f"| {c['name']} | {c['expected']} | {c['verdict']} | "
                     f"{c['expected_rank']} ({c['expected_verdict']}) | "
                     f"{c['expected_sizes']} | {c['rmse_before']:.2f} -> "
                     f"{c['rmse_after']:.2f} ({c['top']}: {c['improved']}) | "
                     f"{c['tests']} ({c['runs']}) | "
                     f"{c['wall_s'] / 60:.1f} min |")
    lines += [""] + [f"- {c['name']}: {c['theory']}." for c in cases]
    return "\n".join(lines) + "\n"


def main():
    ap = parser(__doc__, None, None, None, 2, design=False)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    study = load_study(args.study, args.resolution)
    design = study.subset(list(ANGLES), [0.0, 4.0], ["ucs", "triaxial"], args.packings)
    base = output_dir(study, args.out)
    folder = base / "continuum_proof"
    client, cluster = open_client(args.workers)
    try:
        calibrated = calibrated_model(args, design, base, client)
        cases = []
        for s in continuum_sets(lab_values(study), args.noise, args.seed):
            cases.append(run_set(s, calibrated, client, folder, args.noise, args.seed))
            c = cases[-1]
            print(f"{c['name']}: {c['verdict']} (expected {c['expected']}, ranked "
                  f"{c['expected_rank']}: {c['expected_sizes']}); {c['runs']} runs, "
                  f"{c['wall_s'] / 60:.1f} min", file=sys.stderr, flush=True)
    finally:
        client.close()
        cluster.close()
    (folder / "proof.json").write_text(json.dumps(cases, indent=1, default=str))
    text = summary_markdown(cases, design, args.noise)
    (folder / "proof.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
