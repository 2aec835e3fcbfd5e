"""What to measure next, proven: a hidden effect the diagnosis cannot decide
on a sparse design; the test it recommends is then measured (made by the
model with the hidden effect, on packings it has never seen, as replicate
specimens) and added to the measurements, or, where it recommends the model
on more packings, the model is run so; diagnosed again, the verdict should
name the hidden effect.
"""
from dataclasses import replace
from pathlib import Path

from pipeline.loop.diagnose import diagnose
from pipeline.report.diagnosis_text import plan_text
from pipeline.spec.measurements import load_measurements
from pipeline.spec.points import SLENDERNESS, Point
from pipeline.workflow.synthesize import synthesize, unseen


def point_study(study, test, angle_deg, confinement_mpa):
    """``study`` reduced to one test point, on its grid or off it."""
    conf = float(confinement_mpa) if test == "triaxial" else 0.0
    return replace(study, angles_deg=(float(angle_deg),), confinements_mpa=(conf,),
                   tests=(test,))


def with_rows_of(first, second, out):
    """``first``'s measurements CSV with ``second``'s data rows appended, under
    a header with the columns of both (a cell a file has no column for is
    empty)."""
    def parts(path):
        lines = Path(path).read_text().splitlines()
        head = next(i for i, ln in enumerate(lines) if ln and not ln.startswith("#"))
        return lines[:head], lines[head].split(","), [ln for ln in lines[head + 1:] if ln]

    comments, names, rows = parts(first)
    _, more, added = parts(second)
    columns = names + [c for c in more if c not in names]

    def widened(header, lines):
        return [",".join(dict(zip(header, ln.split(","))).get(c, "") for c in columns)
                for ln in lines]

    out = Path(out)
    out.write_text("\n".join(comments + [",".join(columns)] + widened(names, rows)
                             + widened(more, added)) + "\n")
    return out


def decided(diag, hidden):
    return diag["verdict"]["verdict"] == f"missing effect: {hidden}"


def planned_case(as_is, calibrated, hidden, values, folder, base, client, address,
                 noise=0.03, seed=0, specimens=3, plan_runs=False, log=print):
    """One case: the design's measurements with ``hidden`` ({parameter: value})
    on unseen packings, diagnosed; if undecided, the first recommended test
    measured and added, diagnosed again (``plan_runs``: the recommendation
    from sensitivities run at the candidates). Returns a dict of the case."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    rock = unseen(as_is, specimens)
    effects = {hidden: values}
    stem = hidden + "".join(f"_{k}{v:g}" for k, v in sorted(values.items()))
    csv = folder / f"{stem}_design.csv"
    runs = synthesize(rock, effects, noise, seed, csv, base, scheduler=address,
                      progress=False, replicates=True)["computed"]
    diag = diagnose(calibrated, load_measurements(csv), client, base / "tasks",
                    calibration_data=False, plan_runs=plan_runs)
    case = dict(hidden=hidden, values=values, points=len(diag["points"]),
                verdict=diag["verdict"]["verdict"], p_lack_of_fit=diag["verdict"]["p_lack_of_fit"],
                top=diag["ranking"][0]["effect"], plan=diag["next_tests"],
                runs=runs + diag["runs_computed"])
    log(f"{hidden} {values}: {case['verdict']!r} (top {case['top']}); plan "
        f"{case['plan']['criterion']}: " + "; ".join(
            f"{plan_text(t)} se {t['se_before']:.3g} -> {t['se_after']:.3g}"
            for t in case["plan"]["tests"]))
    if decided(diag, hidden) or not case["plan"]["tests"]:
        return case
    t = case["plan"]["tests"][0]
    model, both, runs = calibrated, csv, 0
    if t["kind"] == "packings":
        model = calibrated.with_packings(t["packings"])
    else:
        extra = folder / f"{stem}_added.csv"
        point = Point(t["test"], t["angle_deg"], t["confinement_mpa"] if t["test"] == "triaxial"
                      else 0.0, t.get("slenderness", SLENDERNESS))
        # more specimens at a measured point are other cores than its first ones
        lab = unseen(as_is, t.get("specimens", specimens),
                     offset=specimens if t["kind"] == "specimens" else 0)
        runs = synthesize(point_study(lab, t["test"], t["angle_deg"], t["confinement_mpa"]),
                          effects, noise, seed + 1, extra, base, scheduler=address,
                          progress=False, replicates=True,
                          shaped=[] if point.standard else [point],
                          grid=point.standard)["computed"]
        both = with_rows_of(csv, extra, folder / f"{stem}_design_and_added.csv")
    after = diagnose(model, load_measurements(both), client, base / "tasks",
                     calibration_data=False)

    def se(d, name):
        row = next(r for r in d["ranking"] if r["effect"] == name)
        return row["parameters"][0]["implied_se"]

    planned_for = case["plan"]["effects"][0]
    case.update(added=t, verdict_after=after["verdict"]["verdict"],
                p_lack_of_fit_after=after["verdict"]["p_lack_of_fit"],
                top_after=after["ranking"][0]["effect"],
                se_after_measured=se(after, planned_for),
                hidden_se=(se(diag, hidden), se(after, hidden)),
                turned=decided(after, hidden), runs=case["runs"] + runs + after["runs_computed"])
    log(f"  added {plan_text(t)}: {case['verdict_after']!r}")
    return case
