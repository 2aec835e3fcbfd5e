"""The diagnosis loop on measurements from continuum theory (pipeline.workflow.
continuum), not from the engine: each set written, diagnosed against the
calibrated model and improved with the top-ranked effect of its last
diagnosis; the loop's answer (pipeline.loop.verdict.loop_answer) set against
the one the theory implies.

When a set's verdict is not the expected one, or is and leaves a parameter of
the effect undetermined, and the diagnosis recommends something to add, that
is done and the set diagnosed again: more specimens or a new test made by the
set's theory (each specimen its own noise draw), or the model on more
packings.

Writes <results>/<study>/continuum_proof/: each set's CSV, its diagnosis report
folder (and <set>_measured_next/ where the recommendation was followed),
proof.json and proof.md, re-written after each set. ``--sets`` re-runs only the
sets named and keeps the others' cases from the proof.json already there.

Usage: python benchmarks/continuum_proof.py [STUDY] [--resolution quick]
       [--packings 2] [--noise 0.03] [--seed 0] [--out results] [--sets A,B]
"""
import json
import sys
import time

from proof_args import calibrated_model, parser

from pipeline.loop.diagnose import diagnose
from pipeline.loop.improve import improve
from pipeline.loop.plan import REPLICATES
from pipeline.report.diagnosis import write_diagnosis_report, write_improve_report
from pipeline.report.diagnosis_text import fitted_text, plan_text, sizes_text
from pipeline.run.scheduler import open_client
from pipeline.spec.measurements import load_measurements
from pipeline.spec.study import load_study
from pipeline.workflow.continuum import ANGLES, continuum_sets, measured_again, write_set
from pipeline.workflow.plan_proof import with_rows_of
from pipeline.workflow.synthesize import write_csv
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
    wall = time.perf_counter() - t0
    write_diagnosis_report(diag, folder / s["name"], csv.name, calibrated)
    t0 = time.perf_counter()
    after, follow = measured_next(s, diag, calibrated, client, csv, noise, seed)
    wall_next = time.perf_counter() - t0
    if after:
        print(f"{s['name']}: {diag['verdict']['verdict']}; {after['added']}: "
              f"{after['verdict_after']}", file=sys.stderr, flush=True)
    # improve the leading candidate of the last diagnosis, on what it compared
    model, last_measured, last, last_folder = follow or (calibrated, measured, diag,
                                                         folder / s["name"])
    top = last["ranking"][0]
    t0 = time.perf_counter()
    imp = improve(model, last_measured, top["effect"], client, folder.parent / "tasks",
                  diagnosis=last, progress=True)
    wall_improve = time.perf_counter() - t0
    write_improve_report(imp, last_folder)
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
                improved_on="the diagnosis after the plan" if follow else "the diagnosis",
                rmse_before=imp["weighted_rmse_before"],
                rmse_after=imp["weighted_rmse_after"],
                lack_of_fit_after=imp["lack_of_fit_after"], answer=imp["answer"],
                got_expected=imp["answer"].startswith(f"missing effect: {s['expected']}"),
                runs=diag["runs_computed"] + imp["runs_computed"],
                tests=sum(r["runs_computed"] + r["runs_cached"] for r in (diag, imp)),
                wall_s=wall, wall_improve_s=wall_improve,
                measured_next=after and dict(after, wall_s=wall_next))


def measured_next(s, diag, calibrated, client, csv, noise, seed):
    """Where the verdict is not the expected one, or is and the plan sizes a
    parameter these data do not determine, the first thing the plan
    recommends, done (more specimens or a new test from the theory, with
    noise seeds of their own; or the model on more packings), and the set
    diagnosed again: (a dict of what was done and found, (model, measurements,
    diagnosis, report folder) of the new diagnosis), or (None, None) when the
    verdict is right and nothing is to be sized, or the plan is empty."""
    plan = diag["next_tests"]
    right = diag["verdict"]["verdict"] == f"missing effect: {s['expected']}"
    if (right and not plan.get("sized")) or not plan["tests"]:
        return None, None
    t = plan["tests"][0]
    model, both = calibrated, csv
    if t["kind"] == "packings":
        model = calibrated.with_packings(t["packings"])
    else:
        rows = measured_again(s, t["test"], t["angle_deg"], t["confinement_mpa"],
                              t["quantities"], t.get("specimens", REPLICATES), noise,
                              seed + 100)
        if not rows:
            return dict(added=plan_text(t), verdict_after=None, turned=False,
                        why="the theory gives no value there"), None
        extra = write_csv(rows, csv.with_name(f"{s['name']}_added.csv"),
                          f"{plan_text(t)}, made by the set's theory: {s['theory']}; relative "
                          f"noise {noise:g}, seed {seed + 100}")
        both = with_rows_of(csv, extra, csv.with_name(f"{s['name']}_and_added.csv"))
    measured = load_measurements(both)
    after = diagnose(model, measured, client, csv.parent.parent / "tasks", progress=True)
    out = csv.parent / f"{s['name']}_measured_next"
    write_diagnosis_report(after, out, both.name, model)
    return dict(added=plan_text(t), criterion=plan["criterion"],
                expected_rise=t["lack_of_fit_rise"], verdict_after=after["verdict"]["verdict"],
                p_lack_of_fit_after=after["verdict"]["p_lack_of_fit"],
                top_after=after["ranking"][0]["effect"],
                turned=after["verdict"]["verdict"] == f"missing effect: {s['expected']}",
                sized=plan.get("sized") and dict(
                    name=plan["sized"], before=parameter_of(diag, s["expected"], plan["sized"]),
                    after=parameter_of(after, s["expected"], plan["sized"])),
                runs=after["runs_computed"]), (model, measured, after, out)


def parameter_of(diagnosis, effect, name):
    """(implied value, its s.e., determined, sized) of ``effect``'s parameter
    ``name`` in ``diagnosis``."""
    row = next(r for r in diagnosis["ranking"] if r["effect"] == effect)
    p = next(q for q in row["parameters"] if q["name"] == name)
    return p["implied_value"], p["implied_se"], p["determined"], p["sized"]


def summary_markdown(cases, design, noise):
    lines = ["# The loop on continuum-theory measurements", "",
             f"Model: {design.name}, {design.resolution} resolution, {design.packings} "
             f"packings; {noise:g} relative noise. Each set is made by a published theory, "
             "not by the engine (pipeline/workflow/continuum.py).", "",
             "The loop's answer is the diagnosis' verdict, except where that says "
             "structure remains and the leading candidate, re-run and fitted by improve, "
             "leaves the misfit within the noise, on the model's packings and on packings "
             "none of the fit's runs had (pipeline.loop.verdict.loop_answer). "
             "Improve runs on the last diagnosis: the one after the plan's recommendation "
             "where that was followed (below).", "",
             "| set | expected | verdict | expected effect ranked | its sizes | "
             "weighted RMSE before -> after improve (top effect) | lack of fit after the "
             "re-run | loop's answer | loop tests (run now) | loop wall |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for c in cases:
        left = c.get("lack_of_fit_after")
        rerun = (f"{left['misfit']:.1f} on {left['dof']} dof, p {left['p_value']:.2g}"
                 if left else "-")
        lines.append(f"| {c['name']} | {c['expected']} | {c['verdict']} | "
                     f"{c['expected_rank']} ({c['expected_verdict']}) | "
                     f"{c['expected_sizes']} | {c['rmse_before']:.2f} -> "
                     f"{c['rmse_after']:.2f} ({c['top']}: {c['improved']}; on "
                     f"{c.get('improved_on', 'the diagnosis')}) | {rerun} | "
                     f"{c.get('answer', c['verdict'])} | {c['tests']} ({c['runs']}) | "
                     f"{(c['wall_s'] + c.get('wall_improve_s', 0.0)) / 60:.1f} min |")
    lines += [""] + [f"- {c['name']}: {c['theory']}." for c in cases]
    followed = [c for c in cases if c.get("measured_next")]
    if followed:
        lines += ["", "## Where the verdict was not the expected one, or a parameter of the "
                  "expected effect was not determined: what the plan recommended, done", "",
                  "| set | verdict | recommended (criterion) | diagnosed again | "
                  "right verdict | the parameter sized: before -> after | virtual tests run | "
                  "wall |", "|---|---|---|---|---|---|---|---|"]
        for c in followed:
            m = c["measured_next"]
            again = (f"{m['verdict_after']} (lack of fit p {m['p_lack_of_fit_after']:.2g})"
                     if m["verdict_after"] else m["why"])
            lines.append(f"| {c['name']} | {c['verdict']} | {m['added']} ({m.get('criterion')}; "
                         f"expected lack-of-fit rise {m.get('expected_rise', 0):.1f}) | "
                         f"{again} | {'yes' if m['turned'] else 'no'} | "
                         f"{sized_text(m.get('sized'))} | {m.get('runs', 0)} | "
                         f"{m['wall_s'] / 60:.1f} min |")
    return "\n".join(lines) + "\n"


def sized_text(sized):
    """"joint_friction 1.34 +- 0.3 (not determined) -> 0.62 +- 0.1", or "-"."""
    if not sized:
        return "-"

    def one(value, se, determined, sized):
        return f"{value:.3g} +- {se:.2g}" + (
            "" if determined else " (sized)" if sized else " (not determined)")
    return f"{sized['name']} {one(*sized['before'])} -> {one(*sized['after'])}"


def main():
    ap = parser(__doc__, None, None, None, 2, design=False)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--sets", help="comma-separated set names to run (default: all); the "
                    "others' cases are kept from the proof.json already written")
    args = ap.parse_args()
    study = load_study(args.study, args.resolution)
    design = study.subset(list(ANGLES), [0.0, 4.0], ["ucs", "triaxial"], args.packings)
    base = output_dir(study, args.out)
    folder = base / "continuum_proof"
    sets = continuum_sets(lab_values(study), args.noise, args.seed)
    names = [s["name"] for s in sets]
    chosen = args.sets.split(",") if args.sets else names
    unknown = [n for n in chosen if n not in names]
    if unknown:
        print(f"error: --sets: unknown set {unknown[0]!r}; the sets are {', '.join(names)}",
              file=sys.stderr)
        sys.exit(2)
    # {set: case}: with --sets, the proof.json already written holds the others'
    cases = {}
    if args.sets and (folder / "proof.json").exists():
        cases = {c["name"]: c for c in json.loads((folder / "proof.json").read_text())}
    client, cluster = open_client(args.workers)
    try:
        calibrated = calibrated_model(args, design, base, client)
        for s in sets:
            if s["name"] not in chosen:
                continue
            cases[s["name"]] = c = run_set(s, calibrated, client, folder, args.noise, args.seed)
            print(f"{c['name']}: {c['verdict']} (expected {c['expected']}, ranked "
                  f"{c['expected_rank']}: {c['expected_sizes']}); {c['runs']} runs, "
                  f"{c['wall_s'] / 60:.1f} min", file=sys.stderr, flush=True)
            # written after each set, so that an interrupted proof keeps the sets done
            text = write_pages(folder, [cases[n] for n in names if n in cases], design,
                               args.noise)
    finally:
        client.close()
        cluster.close()
    print(text)


def write_pages(folder, cases, design, noise):
    """proof.json and proof.md of ``cases``; the page's text."""
    (folder / "proof.json").write_text(json.dumps(cases, indent=1, default=str))
    text = summary_markdown(cases, design, noise)
    (folder / "proof.md").write_text(text)
    return text


if __name__ == "__main__":
    main()
