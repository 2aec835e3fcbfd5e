"""Commands of the model-versus-measurement loop and the results: compare,
synthesize, diagnose, improve and plot."""
from pipeline.cli.common import InputError, checked, emit, load_results, log, numbers, params


def compare_cmd(args):
    from pathlib import Path
    from pipeline.loop.compare import compare, metrics
    from pipeline.report.canvas import save
    from pipeline.report.diagnosis import where_it_fails_figure
    from pipeline.spec.measurements import derived_envelopes, load_measurements
    checked("--default-std", args.default_std, 0.0, 1.0, lo_open=True)
    path, ds = load_results(args.results)
    try:
        measured = load_measurements(args.measurements)
        derived = derived_envelopes(measured)
        if derived:
            log("cohesion and friction angle at "
                + ", ".join(f"{a:g}" for a in sorted({m.angle_deg for m in derived}))
                + " deg: the Mohr-Coulomb fit of the file's peak stresses (no envelope rows)")
        rows = compare(ds, measured + derived, args.default_std)
    except (OSError, ValueError, KeyError) as err:
        raise InputError(str(err)) from None
    out = Path(args.out or path.parent / "compare")
    keys = list(rows[0])
    try:
        out.mkdir(parents=True, exist_ok=True)
        table = out / "compare.csv"
        table.write_text("\n".join([",".join(keys)] + [",".join(
            f"{r[k]:.6g}" if isinstance(r[k], float) else str(r[k]) for k in keys)
            for r in rows]) + "\n")
        figure = save(where_it_fails_figure(rows), out / "where_it_fails.png")
    except OSError as err:
        raise InputError(f"--out {out}: cannot write there: {err}") from None
    m = metrics(rows)
    lines = [f"{len(rows)} measured points, {m['overall']['failing']} failing (|z| > 2); "
             f"weighted RMSE {m['overall']['weighted_rmse']:.2f}, "
             f"RMS relative error {100 * m['overall']['rms_rel_error']:.1f} %",
             f"  {'quantity':<20}{'points':>7}{'failing':>8}{'RMS rel. error':>16}{'max |z|':>9}"]
    for q, s in m["per_quantity"].items():
        lines.append(f"  {q:<20}{s['points']:>7}{s['failing']:>8}"
                     f"{100 * s['rms_rel_error']:>15.1f}%{s['max_abs_z']:>9.2f}")
    for q, s in m["per_quantity"].items():
        if s.get("replicated_points"):
            lines.append(f"  {q}: scatter between specimens {100 * s['specimen_scatter_rel']:.1f} "
                         f"% ({s['replicated_points']} replicated points), between the model's "
                         f"packings {100 * s['packing_scatter_rel']:.1f} %")
    lines += [f"table: {table}", f"figure: {figure}"]
    emit(args, "\n".join(lines), dict(metrics=m, table=str(table), figure=str(figure),
                                      rows=rows))
    return 0


def synthesize_cmd(args):
    from dem_core.effects import check_effects
    from pipeline.spec.points import Point, check_slenderness
    from pipeline.spec.study import load_study
    from pipeline.workflow.study import output_dir
    from pipeline.workflow.synthesize import synthesize, unseen
    try:
        study = load_study(args.study, args.resolution).subset(
            numbers("--angles", args.angles), numbers("--confinements", args.confinements),
            args.tests.split(",") if args.tests else None)
        effects = check_effects({args.effect: params(args.param)} if args.effect else {})
        shaped = [Point("ucs", a, 0.0, check_slenderness(s, "ucs", "--ucs-slenderness"))
                  for s in numbers("--ucs-slenderness", args.ucs_slenderness) or ()
                  for a in study.angles_deg]
    except ValueError as err:
        raise InputError(str(err)) from None
    checked("--noise", args.noise, 0.0, 1.0)
    checked("--seed", args.seed, 0, 2 ** 32 - 1, integer=True)
    if args.specimens is not None:
        checked("--specimens", args.specimens, 2, 100, integer=True)
        study = unseen(study, args.specimens)
    log(f"synthesizing {study.name} at '{study.resolution}' resolution with "
        f"{'effect ' + args.effect if args.effect else 'no hidden effect'} ...")
    res = synthesize(study, effects, args.noise, args.seed, args.out,
                     output_dir(study, args.workdir), args.workers or 2, args.scheduler,
                     progress=not args.no_progress, replicates=args.specimens is not None,
                     shaped=shaped)
    emit(args, f"{res['rows']} measurements -> {res['output']}", res)
    return 0


def _loop_inputs(args, effect_names):
    """(study, measurements, results folder) of a loop command; InputError on
    a bad study, measurements file or effect name."""
    from dem_core.effects import get
    from pipeline.spec.measurements import load_measurements
    from pipeline.spec.study import load_study
    from pipeline.workflow.study import output_dir
    try:
        study = load_study(args.study, args.resolution)
        if args.packings is not None:
            study = study.with_packings(args.packings)
        measurements = load_measurements(args.measurements)
        for name in effect_names:
            get(name)
    except ValueError as err:
        raise InputError(str(err)) from None
    return study, measurements, output_dir(study, args.out)


def _on_calibrated(args, study, folder, what, work):
    """``work(calibrated study, LazyClient)`` on a lazily opened cluster, after the
    study's calibration (loaded, or run); its dict result gains ``study``,
    ``calibration_misfits_pct`` and ``calibration_holdout`` (the calibration's
    held-out check, None when it has none). A calibration that missed its tolerance is
    refused (InputError) unless ``--accept-misfit``: the loop would read the
    calibration's own misfit as a missing effect."""
    from pipeline.run.scheduler import LazyClient, SchedulerUnreachable
    try:
        with LazyClient(args.workers or 2, args.scheduler) as client:
            study, missed, holdout = _calibrated(args, study, folder, client)
            log(what + " ...")
            return dict(work(study, client), study=study, calibration_misfits_pct=missed,
                        calibration_holdout=holdout)
    except (SchedulerUnreachable, ValueError) as err:
        raise InputError(str(err)) from None


def _calibrated(args, study, folder, client):
    """(the study with its calibrated material and the loop's packing layout,
    {quantity: missed by %}, the calibration's held-out check or None); the
    calibration is loaded, or run on ``client`` (a LazyClient), on the study's
    own layout."""
    from pipeline.calibrate.saved import ensure_calibrated, misfit_text, misfits
    if not study.calibration:
        return study.with_packing_layout(args.packing_layout), {}, None
    calibration = ensure_calibrated(study, folder, client, log)
    missed = misfits(calibration)
    if missed and not args.accept_misfit:
        raise InputError(misfit_text(calibration) + "; the diagnosis would read that "
                         "misfit as a missing effect: calibrate at a finer resolution, or "
                         "give --accept-misfit")
    return (study.with_material(calibration["material"])
            .with_packing_layout(args.packing_layout), missed, calibration.get("holdout"))


def _misfit_warning(result, study):
    from pipeline.calibrate.saved import accepted_misfit_text
    text = accepted_misfit_text(result["calibration_misfits_pct"], study.resolution)
    return ["WARNING " + text] if text else []


def diagnose_cmd(args):
    from pathlib import Path
    from pipeline.loop.diagnose import diagnose
    from pipeline.loop.screen import screen_and_confirm
    from pipeline.report.diagnosis import held_miss_lines, write_diagnosis_report
    from pipeline.report.diagnosis_text import (model_share_text, nothing_to_add_text,
                                                plan_text, screening_summary, sizes_text,
                                                unmeasured_lines, verdict_text)
    candidates = args.effects.split(",") if args.effects else None
    study, measurements, folder = _loop_inputs(args, candidates or [])
    coarse = _screen_study(args, study)
    options = dict(progress=not args.no_progress,
                   calibration_data=not args.no_calibration_data, plan_runs=args.plan_runs)

    def work(st, client):
        if coarse is None:
            return diagnose(st, measurements, client(), folder / "tasks", candidates,
                            **options)
        screened, missed, _ = _calibrated(args, coarse, folder, client)
        log(f"screening at '{coarse.resolution}' resolution, then confirming the "
            f"{args.screen_keep} leading candidates at '{st.resolution}' ...")
        res = screen_and_confirm(screened, st, measurements, client(), folder / "tasks",
                                 candidates, keep=args.screen_keep, **options)
        res["screening"]["calibration_misfits_pct"] = missed
        return res

    result = _on_calibrated(args, study, folder, f"diagnosing {study.name} against "
                            f"{Path(args.measurements).name}", work)
    study = result.pop("study")
    paths = write_diagnosis_report(result, folder / "diagnosis", Path(args.measurements).name,
                                   study)
    lines = (_misfit_warning(result, study) + held_miss_lines(result) + unmeasured_lines(result)
             + [f"verdict: {verdict_text(result['verdict'])}"])
    if "screening" in result:
        lines = screening_summary(result["screening"]) + lines
    for r in result["ranking"]:
        lines.append(f"  {r['effect']:<22} score {r['score']:7.1f}  p {r['p_value']:.2g}  "
                     f"{sizes_text(r)}  "
                     f"aliasing {r['aliasing']:.2f}  {r['verdict']}")
    plan = result["next_tests"]
    if plan["tests"]:
        lines.append(f"measure next (to {plan['criterion']}; sensitivities "
                     f"{plan['sensitivities']}):")
        lines += [f"  {plan_text(t):<28} {t['parameter']} s.e. {t['se_before']:.3g} -> "
                  f"{t['se_after']:.3g}, separation {t['separation']:.1f}, lack of fit "
                  f"+{t['lack_of_fit_rise']:.1f} if real"
                  for t in plan["tests"]]
        if "model_share" in plan:
            lines.append(" " + model_share_text(plan))
    elif plan.get("criterion"):
        lines.append("measure next: " + nothing_to_add_text(plan))
    lines.append(f"report: {paths['report']}")
    emit(args, "\n".join(lines), dict(result, **paths))
    return 0


def _screen_study(args, study):
    """The study at the coarser resolution of ``--screen``, or None."""
    from pipeline.spec.resolution import RESOLUTIONS
    from pipeline.spec.study import load_study
    if not args.screen:
        return None
    checked("--screen-keep", args.screen_keep, 1, 20, integer=True)
    scale = RESOLUTIONS[study.resolution].radius_scale
    coarser = [n for n, r in RESOLUTIONS.items() if r.radius_scale > scale]
    if args.screen not in coarser:
        raise InputError(f"--screen {args.screen}: must be a resolution coarser than the "
                         f"study's '{study.resolution}'"
                         + (f" (one of: {', '.join(coarser)})" if coarser else
                            " (there is none)"))
    try:
        return load_study(args.study, args.screen)
    except ValueError as err:
        raise InputError(str(err)) from None


def improve_cmd(args):
    from pipeline.loop.improve import improve
    from pipeline.report.diagnosis import write_improve_report
    from pipeline.report.diagnosis_text import fitted_text
    from pipeline.report.improve_text import profile_text, refined_text, rerun_text
    checked("--profile-probes", args.profile_probes, 0, 4, integer=True)
    checked("--search-runs", args.search_runs, 0, 16, integer=True)
    study, measurements, folder = _loop_inputs(args, [args.effect])
    res = _on_calibrated(args, study, folder, f"improving {study.name} with {args.effect}",
                         lambda st, client: improve(
                             st, measurements, args.effect, client(), folder / "tasks",
                             progress=not args.no_progress,
                             calibration_data=not args.no_calibration_data,
                             probes=args.profile_probes, refine_evals=args.search_runs))
    study = res.pop("study")
    paths = write_improve_report(res, folder / "diagnosis")
    if res["kept_start"]:
        head = f"{args.effect} made no fit better: the model without it is kept"
    else:
        head = f"{args.effect}: {fitted_text(res)}" + (
            f"; {profile_text(res)}" if res["profile"] else "")
    rerun = rerun_text(res)
    text = "".join(w + "\n" for w in _misfit_warning(res, study)) + (
        f"{head}; weighted RMSE {res['weighted_rmse_before']:.2f} -> "
        f"{res['weighted_rmse_after']:.2f} ({res['evaluations']} evaluations, "
        f"{res['runs_computed']} virtual tests run, {res['runs_cached']} from the cache)\n"
        + "".join(f"{line}\n" for line in (refined_text(res), rerun) if line)
        + f"the loop's answer: {res['answer']}\n"
        f"report: {paths['report']}\ntable: {paths['table']}\n"
        f"figures: {', '.join(paths['figures'])}")
    emit(args, text, dict(res, **paths))
    return 0


def plot_cmd(args):
    from pathlib import Path
    from pipeline.analysis.anisotropy import property_grid
    from pipeline.report.anisotropy import anisotropy_comparison_figure
    from pipeline.report.canvas import save
    from pipeline.report.study import write_study_report
    from pipeline.spec.measurements import load_measurements
    from pipeline.spec.quantities import PROPERTIES
    path, ds = load_results(args.results)
    others = [load_results(name) for name in args.against or []]
    try:
        lab = load_measurements(args.lab) if args.lab else None
    except (OSError, ValueError) as err:
        raise InputError(str(err)) from None
    out = Path(args.out or path.parent)
    tagged = _tags([(path, ds), *others])
    for (other, _), (_, d) in zip(others, tagged[1:]):
        if not any(property_grid(d, n) is not None for n in PROPERTIES):
            raise InputError(f"--against {other}: it holds none of the properties the "
                             f"comparison draws ({', '.join(PROPERTIES)})")
    try:
        figures = write_study_report(ds, out, lab)
        if others:
            figures["comparison_figure"] = str(save(anisotropy_comparison_figure(tagged, lab),
                                                    out / "anisotropy_comparison.png"))
    except OSError as err:
        raise InputError(f"--out {out}: cannot write the figures there: {err}") from None
    emit(args, "\n".join(f"{k}: {v}" for k, v in figures.items()), figures)
    return 0


def _tags(loaded):
    """A distinct legend label per (path, dataset): its study and resolution,
    with the file's name when two would read alike."""
    import json
    tags = [f"{json.loads(d.attrs['study'])['name'] if 'study' in d.attrs else p.stem} "
            f"{d.attrs.get('resolution', '')}".strip() for p, d in loaded]
    return [(f"{t} ({p.parent.name}/{p.name})" if tags.count(t) > 1 else t, d)
            for t, (p, d) in zip(tags, loaded)]
