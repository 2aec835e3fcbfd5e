"""Commands on a study: run, calibrate, test-one and the effects listing."""
from dataclasses import replace

from pipeline.cli.common import InputError, emit, log


def _share(rec, key):
    return f"{rec[key] / rec['peak_stress_mpa']:.0%}"


def test_one_cmd(args):
    from pipeline.spec.measurements import shape_text
    from pipeline.run import experiment
    spec, model, material = _one_point(args)
    log(f"material: {material}")
    log(f"running {spec.test} at {spec.angle_deg:g} deg{shape_text(spec.slenderness)}, "
        f"packing {spec.packing}, "
        f"'{spec.resolution}' resolution ...")
    try:
        rec, result = experiment.run(spec, model)
    except experiment.SimulationUnstable as err:
        emit(args, f"failed: {err}", dict(status="failed", reason=str(err)))
        return 1
    rec["material"] = material
    if args.figure:
        from pipeline.report.canvas import save
        from pipeline.report.figures import test_figure
        try:
            rec["figure"] = str(save(test_figure(result, f"material: {material}"),
                                     args.figure))
        except OSError as err:
            raise InputError(f"--figure {args.figure}: cannot write it: {err}") from None
    lines = [f"{spec.test} at {spec.angle_deg:g} deg"
             + (f", confinement {spec.confinement_mpa:g} MPa" if spec.confinement_mpa else "")
             + shape_text(spec.slenderness)
             + f", packing {spec.packing}, {rec['resolution']} resolution "
             f"({rec['n_particles']} discs, {rec['n_contacts']} flat joints)"]
    if spec.test == "brazilian":
        lines.append(f"  tensile strength   {rec['tensile_strength_mpa']:8.2f} MPa")
    else:
        lines += [f"  peak stress        {rec['peak_stress_mpa']:8.2f} MPa",
                  f"  Young's modulus    {rec['youngs_modulus_gpa']:8.2f} GPa (tangent at 50 %, "
                  "central gauge)",
                  f"  Poisson's ratio    {rec['poisson_ratio']:8.3f}",
                  f"  crack initiation   {rec['crack_initiation_stress_mpa']:8.2f} MPa "
                  f"({_share(rec, 'crack_initiation_stress_mpa')} of the peak)",
                  f"  crack damage       {rec['crack_damage_stress_mpa']:8.2f} MPa "
                  f"({_share(rec, 'crack_damage_stress_mpa')} of the peak)"]
    if "confinement_error_to_peak" in rec:
        lines.append(f"  sigma_3 held to    {100 * rec['confinement_error_to_peak']:8.2f} % "
                     "up to peak")
    cr = rec["cracks"]
    lines.append(f"  cracks             {cr['total']:8d} ({cr['tension']} tensile, "
                 f"{cr['shear']} shear)")
    lines.append(f"  {rec['steps']} steps of {rec['dt']:.3g} s in {rec['wall_time_s']:.1f} s "
                 f"(stopped: {rec['stop_reason']})")
    if args.figure:
        lines.append(f"  figure: {rec['figure']}")
    emit(args, "\n".join(lines), rec)
    return 0


def _one_point(args):
    """(TestSpec, Model, which material in words) of test-one: a point of the
    study with its settings and calibrated material, or without a study the
    seed paper's Table 3 material with default settings."""
    from pipeline.spec.microparameters import PAPER_TABLE3, to_model
    from pipeline.spec.points import TestSpec
    try:
        spec = TestSpec(test=args.test, angle_deg=args.angle, confinement_mpa=args.confinement,
                        packing=args.packing, resolution=args.resolution or "quick",
                        lateral_boundary=args.boundary or "",
                        slenderness=args.slenderness).validate()
        if args.study is None:
            return spec, to_model(PAPER_TABLE3), ("the seed paper's Table 3 as published "
                                                  "(uncalibrated), default settings; "
                                                  "--study runs a study's point")
        from pipeline.calibrate.saved import load_saved, saved_path
        from pipeline.spec.study import load_study
        from pipeline.workflow.study import output_dir
        study = load_study(args.study, args.resolution)
        spec = study.spec(args.test, args.angle, args.confinement, args.packing,
                          args.slenderness)
        if args.boundary:
            spec = replace(spec, lateral_boundary=args.boundary)
        spec.validate()
    except ValueError as err:
        raise InputError(str(err)) from None
    folder = output_dir(study, args.out)
    saved = load_saved(study, folder) if study.calibration else None
    if saved is not None:
        study = study.with_material(saved["material"])
        material = (f"study {study.name}, calibrated "
                    f"({saved_path(folder, study.resolution)})")
    elif study.calibration:
        material = (f"study {study.name} as written, UNCALIBRATED: no calibration saved at "
                    f"'{study.resolution}' resolution in {folder} (`dem-study calibrate` "
                    "makes one)")
    else:
        material = f"study {study.name} as written (it names no calibration data)"
    if study.effects:
        material += "; effects " + ", ".join(study.effects)
    return spec, study.model(), material


def run_cmd(args):
    from pipeline.run.sweep import study_tasks
    from pipeline.spec.study import load_study
    from pipeline.workflow.study import output_dir, run_study, sweep_dir
    try:
        study = load_study(args.study, args.resolution)
        if args.workers is not None and args.workers < 1:
            raise ValueError(f"--workers = {args.workers} must be >= 1")
    except ValueError as err:
        raise InputError(str(err)) from None
    n = len(study_tasks(study))
    log(f"study {study.name}: {n} virtual tests at '{study.resolution}' resolution -> "
        f"{sweep_dir(study, output_dir(study, args.out))}")
    from pipeline.run.scheduler import SchedulerUnreachable
    try:
        summary = run_study(study, args.out, args.workers or 2, args.scheduler,
                            progress=not args.no_progress, calibrate=not args.no_calibration)
    except SchedulerUnreachable as err:
        raise InputError(str(err)) from None
    except KeyboardInterrupt:
        log("\ninterrupted: finished tests are cached; run the same command again to resume")
        return 130
    text = _calibration_text(summary["calibration"]) if summary["calibration"] else ""
    text += (f"{summary['tasks']} tests: {summary['computed']} computed, {summary['cached']} "
             f"from cache, {summary['failed']} failed; {summary['wall_time_s']:.1f} s\n"
             f"results: {summary['output']}"
             + (" (unchanged: the file there holds these numbers)"
                if summary["output_unchanged"] else ""))
    for f in summary["failures"][:5]:
        text += (f"\n  failed: {f['test']} at {f['angle_deg']:g} deg, "
                 f"{f['confinement_mpa']:g} MPa, packing {f['packing']}: {f['reason']}")
    if len(summary["failures"]) > 5:
        text += f"\n  ... and {len(summary['failures']) - 5} more (see the netCDF attrs)"
    drift = summary["confinement_drift"]
    if drift and drift["above_tolerance"]:
        text += (f"\nWARNING sigma_3 strayed more than {drift['tolerance_pct']:g} % before the "
                 f"peak in {drift['above_tolerance']} of {drift['tests']} triaxial tests "
                 f"(mean {drift['mean_pct']:.1f} %, max {drift['max_pct']:.1f} %, "
                 f"`confinement_error` in the netCDF)"
                 + ("; lateral_boundary \"membrane\" holds it exactly" if drift["boundary"]
                    == "walls" else ""))
    emit(args, text, summary)
    return 0


def _calibration_text(cal):
    from pipeline.calibrate.stages import TOLERANCE
    columns = list(cal["table"][0]["reference"]) if cal["table"] else []
    lines = ["calibration (model versus lab at the calibration angle):",
             f"  {'quantity':<22}{'lab':>9}" + "".join(f"{c:>13}" for c in columns)
             + f"{'model':>9}{'error':>9}"]
    for r in cal["table"]:
        lines.append(f"  {r['quantity'] + ' [' + r['units'] + ']':<22}{r['lab']:>9.2f}"
                     + "".join(f"{r['reference'][c]:>13.2f}" for c in columns)
                     + f"{r['model']:>9.2f}{r['error_pct']:>8.1f}%"
                     + ("  MISSED" if r["missed"] else "")
                     + (f"  ({r['note']})" if r.get("note") else ""))
    lines.append("  knobs: " + ", ".join(f"{k} {v:.4g}" for k, v in cal["knobs"].items()))
    if any(r["missed"] for r in cal["table"]):
        lines.append(f"  WARNING: MISSED = beyond the {100 * TOLERANCE:g} % tolerance; the loop "
                     "(diagnose, improve) refuses this calibration unless --accept-misfit")
    held = _holdout_text(cal["holdout"]) if cal.get("holdout") else ""
    return "\n".join(lines) + "\n" + held


def calibrate_cmd(args):
    from pipeline.calibrate import holdout
    from pipeline.calibrate.saved import (calibration_table, ensure_calibrated,
                                          holdout_misses_text, misfits)
    from pipeline.run.scheduler import LazyClient, SchedulerUnreachable
    from pipeline.spec.study import load_study
    from pipeline.workflow.study import output_dir
    try:
        study = load_study(args.study, args.resolution)
    except ValueError as err:
        raise InputError(str(err)) from None
    if not study.calibration:
        raise InputError(f"study {study.name} names no calibration data (the study's "
                         "calibration field)")
    if args.holdout:
        try:
            holdout.check_holdout_packings(args.holdout)
        except ValueError as err:
            raise InputError(str(err)) from None
    folder = output_dir(study, args.out)
    try:
        with LazyClient(args.workers or 2, args.scheduler) as client:
            result = ensure_calibrated(study, folder, client, log=log, force=args.force)
            # a loaded calibration's recorded check has been warned about already
            warned = holdout_misses_text(result.get("holdout"))
            if args.holdout:
                held = holdout.check(study, result, client, folder, args.holdout)
    except SchedulerUnreachable as err:
        raise InputError(str(err)) from None
    summary = dict(knobs=result["knobs"], table=calibration_table(result),
                   misfits=misfits(result),
                   runs_computed=result["runs_computed"], runs_cached=result["runs_cached"],
                   evaluations=result["evaluations"], wall_time_s=result["wall_time_s"],
                   material=result["material"], holdout=result.get("holdout"))
    text = _calibration_text(summary) + (
        f"{result['evaluations']} evaluations, {result['runs_computed']} virtual tests run, "
        f"{result['runs_cached']} from cache")
    if args.holdout:
        text += (f"\nheld-out check: {held['runs_computed']} virtual tests run, "
                 f"{held['runs_cached']} from cache")
        if (warning := holdout_misses_text(held)) and warning != warned:
            log("WARNING " + warning)
    emit(args, text, summary)
    return 0


def _holdout_text(hold):
    from pipeline.calibrate.holdout import MISS_SE
    from pipeline.calibrate.stages import TOLERANCE
    first, n = hold["first_packing"], hold["packings"]
    lines = [f"held-out check: the calibrated material on {n} packings it was not fitted on "
             f"(packings {first}-{first + n - 1}):",
             f"  {'quantity':<22}{'lab':>9}{'fitted':>9}{'held-out +- s.e.':>19}"
             f"{'error +- s.e.':>17}{'scatter':>9}{'packings':>10}"]
    for r in hold["rows"]:
        held = f"{r['mean']:.2f} +- {r['se']:.2f}"
        error = f"{r['error_pct']:+.1f} +- {r['error_se_pct']:.1f} %"
        lines.append(f"  {r['quantity'] + ' [' + r['units'] + ']':<22}{r['lab']:>9.2f}"
                     f"{r['fitted']:>9.2f}{held:>19}{error:>17}{r['scatter_pct']:>7.0f} %"
                     f"{r['packings_needed'] or '-':>10}"
                     + ("  MISSES" if r["status"] == "misses" else
                        "  unresolved" if r["status"] == "unresolved" else ""))
    lines.append(f"  MISSES: beyond the {100 * TOLERANCE:g} % tolerance by more than "
                 f"{MISS_SE:g} standard errors; unresolved: beyond it, within that. scatter: "
                 "one packing's standard deviation; packings: how many a mean needs for a "
                 f"standard error of {50 * TOLERANCE:g} %")
    return "\n".join(lines) + "\n"


def effects_cmd(args):
    from dem_core.effects import EFFECTS
    listing = [dict(name=e.name, version=e.version, summary=e.summary, reference=e.reference,
                    conflicts=list(e.conflicts),
                    parameters=[dict(name=p.name, off=p.default, lo=p.lo, hi=p.hi, units=p.units,
                                     doc=p.doc) for p in e.parameters])
               for e in EFFECTS.values()]
    lines = []
    for e in listing:
        lines.append(f"{e['name']} (version {e['version']})")
        lines.append("  " + e["summary"])
        for p in e["parameters"]:
            lines.append(f"  - {p['name']} [{p['units']}] in [{p['lo']:g}, {p['hi']:g}], "
                         f"off at {p['off']:g}: {p['doc']}")
        if e["conflicts"]:
            lines.append(f"  conflicts with: {', '.join(e['conflicts'])}")
        lines.append(f"  reference: {e['reference']}")
        lines.append("")
    emit(args, "\n".join(lines), listing)
    return 0
