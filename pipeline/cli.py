"""`python -m pipeline <command>` (also the `dem-study` console script).

Every command takes --json: the last line printed is then one JSON object with
the command's result. Bad input exits with code 2 and one line naming the field.
"""
import argparse
import json
import logging
import math
import sys

log = logging.getLogger("pipeline")


class InputError(Exception):
    """Bad user input: reported as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise InputError(f"{self.prog}: {message}")


def _emit(args, text, payload):
    if text:
        sys.stdout.write(text.rstrip("\n") + "\n")
    if getattr(args, "json", False):
        sys.stdout.write(json.dumps(payload, default=_jsonable) + "\n")


def _jsonable(v):
    if hasattr(v, "item"):
        return v.item()
    raise TypeError(f"not JSON serialisable: {type(v)}")


def _clean(rec):
    return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in rec.items()}


def _test_one(args):
    from pipeline import virtual_test as vt
    from pipeline.materials import PAPER_TABLE3, to_material
    spec = vt.TestSpec(test=args.test, angle_deg=args.angle,
                       confinement_mpa=args.confinement, packing=args.packing,
                       resolution=args.resolution)
    try:
        spec.validate()
    except ValueError as err:
        raise InputError(str(err)) from None
    material = to_material(PAPER_TABLE3)
    sys.stderr.write(f"running {args.test} at {args.angle:g} deg, packing {args.packing}, "
                     f"'{args.resolution}' resolution ...\n")
    try:
        rec, result = vt.run(spec, material)
    except vt.SimulationUnstable as err:
        _emit(args, f"failed: {err}", dict(status="failed", reason=str(err)))
        return 1
    if args.figure:
        from pipeline.figures import test_figure
        rec["figure"] = str(test_figure(result, args.figure))
    lines = [f"{spec.test} at {spec.angle_deg:g} deg"
             + (f", confinement {spec.confinement_mpa:g} MPa" if spec.confinement_mpa else "")
             + f", packing {spec.packing}, {rec['resolution']} resolution "
             f"({rec['n_particles']} discs, {rec['n_contacts']} flat joints)"]
    if spec.test == "brazilian":
        lines.append(f"  tensile strength   {rec['tensile_strength_mpa']:8.2f} MPa")
    else:
        lines += [f"  peak stress        {rec['peak_stress_mpa']:8.2f} MPa",
                  f"  Young's modulus    {rec['youngs_modulus_gpa']:8.2f} GPa (tangent at 50 %)",
                  f"  Poisson's ratio    {rec['poisson_ratio']:8.3f}"]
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
    _emit(args, "\n".join(lines), _clean(rec))
    return 0


def _run(args):
    from pipeline.runner import output_dir, run_study, study_tasks, sweep_dir
    from pipeline.study import load_study
    try:
        study = load_study(args.study, args.resolution)
        if args.workers is not None and args.workers < 1:
            raise ValueError(f"--workers = {args.workers} must be >= 1")
    except ValueError as err:
        raise InputError(str(err)) from None
    n = len(study_tasks(study))
    sys.stderr.write(f"study {study.name}: {n} virtual tests at '{study.resolution}' "
                     f"resolution -> {sweep_dir(study, output_dir(study, args.out))}\n")
    from pipeline.scheduler import SchedulerUnreachable
    try:
        summary = run_study(study, args.out, args.workers or 2, args.scheduler,
                            progress=not args.no_progress, calibrate=not args.no_calibration)
    except SchedulerUnreachable as err:
        raise InputError(str(err)) from None
    except KeyboardInterrupt:
        sys.stderr.write("\ninterrupted: finished tests are cached; run the same command "
                         "again to resume\n")
        return 130
    text = _calibration_text(summary["calibration"]) if summary["calibration"] else ""
    text += (f"{summary['tasks']} tests: {summary['computed']} computed, {summary['cached']} "
            f"from cache, {summary['failed']} failed; {summary['wall_time_s']:.1f} s\n"
            f"results: {summary['output']}")
    for f in summary["failures"][:5]:
        text += (f"\n  failed: {f['test']} at {f['angle_deg']:g} deg, "
                 f"{f['confinement_mpa']:g} MPa, packing {f['packing']}: {f['reason']}")
    if len(summary["failures"]) > 5:
        text += f"\n  ... and {len(summary['failures']) - 5} more (see the netCDF attrs)"
    _emit(args, text, summary)
    return 0


def _calibration_text(cal):
    lines = ["calibration (model versus lab at the calibration angle):",
             f"  {'quantity':<22}{'lab':>9}{'paper PFC2D':>13}{'model':>9}{'error':>9}"]
    for r in cal["table"]:
        lines.append(f"  {r['quantity'] + ' [' + r['units'] + ']':<22}{r['lab']:>9.2f}"
                     f"{r['paper_pfc2d']:>13.2f}{r['model']:>9.2f}{r['error_pct']:>8.1f}%"
                     + (f"  ({r['note']})" if r.get("note") else ""))
    lines.append("  knobs: " + ", ".join(f"{k} {v:.4g}" for k, v in cal["knobs"].items()))
    return "\n".join(lines) + "\n"


def _calibrate(args):
    from pipeline.calibration import calibration_table, ensure_calibrated
    from pipeline.runner import output_dir
    from pipeline.scheduler import LazyClient, SchedulerUnreachable
    from pipeline.study import load_study
    try:
        study = load_study(args.study, args.resolution)
    except ValueError as err:
        raise InputError(str(err)) from None
    if not study.calibration:
        raise InputError(f"study {study.name} names no calibration data (the study's "
                         "calibration field)")
    try:
        with LazyClient(args.workers or 2, args.scheduler) as client:
            result = ensure_calibrated(study, output_dir(study, args.out), client,
                                       log=lambda m: sys.stderr.write(m + "\n"),
                                       force=args.force)
    except SchedulerUnreachable as err:
        raise InputError(str(err)) from None
    summary = dict(knobs=result["knobs"], table=calibration_table(result),
                   runs_computed=result["runs_computed"], runs_cached=result["runs_cached"],
                   evaluations=result["evaluations"], wall_time_s=result["wall_time_s"],
                   material=result["material"])
    text = _calibration_text(summary) + (
        f"{result['evaluations']} evaluations, {result['runs_computed']} virtual tests run, "
        f"{result['runs_cached']} from cache")
    _emit(args, text, summary)
    return 0


def _effects(args):
    from dem_core.effects import EFFECTS
    listing = [dict(name=e.name, summary=e.summary, reference=e.reference,
                    conflicts=list(e.conflicts),
                    parameters=[dict(name=p.name, off=p.off, lo=p.lo, hi=p.hi, units=p.units,
                                     doc=p.doc) for p in e.parameters])
               for e in EFFECTS.values()]
    lines = []
    for e in listing:
        lines.append(f"{e['name']}")
        lines.append("  " + e["summary"])
        for p in e["parameters"]:
            lines.append(f"  - {p['name']} [{p['units']}] in [{p['lo']:g}, {p['hi']:g}], "
                         f"off at {p['off']:g}: {p['doc']}")
        if e["conflicts"]:
            lines.append(f"  conflicts with: {', '.join(e['conflicts'])}")
        lines.append(f"  reference: {e['reference']}")
        lines.append("")
    _emit(args, "\n".join(lines), listing)
    return 0


def _results(name):
    """(path, the loaded study Dataset) of a results netCDF, or InputError."""
    from pathlib import Path
    import xarray as xr
    path = Path(name)
    if not path.is_file():
        raise InputError(f"results file {str(path)!r} does not exist")
    try:
        with xr.open_dataset(path) as ds:
            return path, ds.load()
    except (OSError, ValueError) as err:
        # xarray's message goes on with install advice; its first line is the point
        first = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise InputError(f"{path.name} is not a study dataset: {first}") from None


def _compare(args):
    from pathlib import Path
    from pipeline.compare import compare, metrics, where_it_fails_figure
    from pipeline.measurements import load_measurements
    path, ds = _results(args.results)
    try:
        rows = compare(ds, load_measurements(args.measurements), args.default_std)
    except (OSError, ValueError, KeyError) as err:
        raise InputError(str(err)) from None
    out = Path(args.out or path.parent / "compare")
    out.mkdir(parents=True, exist_ok=True)
    table = out / "compare.csv"
    keys = list(rows[0])
    table.write_text("\n".join([",".join(keys)] + [",".join(
        f"{r[k]:.6g}" if isinstance(r[k], float) else str(r[k]) for k in keys)
        for r in rows]) + "\n")
    figure = where_it_fails_figure(rows, out / "where_it_fails.png")
    m = metrics(rows)
    lines = [f"{len(rows)} measured points, {m['overall']['failing']} failing (|z| > 2); "
             f"weighted RMSE {m['overall']['weighted_rmse']:.2f}, "
             f"RMS relative error {100 * m['overall']['rms_rel_error']:.1f} %",
             f"  {'quantity':<20}{'points':>7}{'failing':>8}{'RMS rel. error':>16}{'max |z|':>9}"]
    for q, s in m["per_quantity"].items():
        lines.append(f"  {q:<20}{s['points']:>7}{s['failing']:>8}"
                     f"{100 * s['rms_rel_error']:>15.1f}%{s['max_abs_z']:>9.2f}")
    lines += [f"table: {table}", f"figure: {figure}"]
    _emit(args, "\n".join(lines), dict(metrics=m, table=str(table), figure=str(figure),
                                        rows=[_clean(r) for r in rows]))
    return 0


def _params(pairs):
    out = {}
    for text in pairs or []:
        name, sep, value = text.partition("=")
        if not sep:
            raise InputError(f"--param {text!r} must be NAME=VALUE")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise InputError(f"--param {name.strip()} = {value!r} is not a number") from None
    return out


def _numbers(flag, text):
    if text is None:
        return None
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"{flag} {text!r} must be comma-separated numbers") from None


def _synthesize(args):
    from dem_core.effects import check_effects
    from pipeline.runner import output_dir
    from pipeline.study import load_study
    from pipeline.synthesize import synthesize
    try:
        study = load_study(args.study, args.resolution).subset(
            _numbers("--angles", args.angles), _numbers("--confinements", args.confinements),
            args.tests.split(",") if args.tests else None)
        effects = check_effects({args.effect: _params(args.param)} if args.effect else {})
        if not 0 <= args.noise <= 1:
            raise ValueError(f"--noise = {args.noise:g} is outside the allowed range [0, 1] "
                             "(a relative standard deviation)")
    except ValueError as err:
        raise InputError(str(err)) from None
    sys.stderr.write(f"synthesizing {study.name} at '{study.resolution}' resolution with "
                     f"{'effect ' + args.effect if args.effect else 'no hidden effect'} ...\n")
    res = synthesize(study, effects, args.noise, args.seed, args.out,
                     output_dir(study, args.workdir), args.workers or 2, args.scheduler,
                     progress=not args.no_progress)
    _emit(args, f"{res['rows']} measurements -> {res['output']}", res)
    return 0


def _loop_inputs(args, effect_names):
    """(study, measurements, results folder) of a loop command; InputError on
    a bad study, measurements file or effect name."""
    from dem_core.effects import get
    from pipeline.measurements import load_measurements
    from pipeline.runner import output_dir
    from pipeline.study import load_study
    try:
        study = load_study(args.study, args.resolution)
        measurements = load_measurements(args.measurements)
        for name in effect_names:
            get(name)
    except ValueError as err:
        raise InputError(str(err)) from None
    return study, measurements, output_dir(study, args.out)


def _on_calibrated(args, study, folder, what, work):
    """``work(calibrated study, client)`` on a lazily opened cluster, after the
    study's calibration (loaded, or run); its dict result gains ``study``."""
    from pipeline.calibration import ensure_calibrated
    from pipeline.scheduler import LazyClient, SchedulerUnreachable
    log = lambda m: sys.stderr.write(m + "\n")   # noqa: E731
    try:
        with LazyClient(args.workers or 2, args.scheduler) as client:
            if study.calibration:
                study = study.with_material(
                    ensure_calibrated(study, folder, client, log)["material"])
            log(what + " ...")
            return dict(work(study, client()), study=study)
    except (SchedulerUnreachable, ValueError) as err:
        raise InputError(str(err)) from None


def _diagnose(args):
    from pathlib import Path
    from pipeline.loop import diagnose, write_report
    candidates = args.effects.split(",") if args.effects else None
    study, measurements, folder = _loop_inputs(args, candidates or [])
    result = _on_calibrated(args, study, folder, f"diagnosing {study.name} against "
                            f"{Path(args.measurements).name}",
                            lambda st, client: diagnose(st, measurements, client,
                                                        folder / "tasks", candidates))
    study = result.pop("study")
    paths = write_report(result, folder / "diagnosis", Path(args.measurements).name, study)
    lines = [f"verdict: {result['verdict']['verdict']}"]
    for r in result["ranking"]:
        lines.append(f"  {r['effect']:<22} score {r['score']:7.1f}  p {r['p_value']:.2g}  "
                     f"{r['parameter']} = {r['implied_value']:.3g} +- {r['implied_se']:.2g}  "
                     f"aliasing {r['aliasing']:.2f}  {r['verdict']}")
    lines.append(f"report: {paths['report']}")
    _emit(args, "\n".join(lines), dict(result, **paths))
    return 0


def _improve(args):
    from pipeline.loop import improve, write_improve_report
    study, measurements, folder = _loop_inputs(args, [args.effect])
    res = _on_calibrated(args, study, folder, f"improving {study.name} with {args.effect}",
                         lambda st, client: improve(st, measurements, args.effect, client,
                                                    folder / "tasks"))
    res.pop("study")
    paths = write_improve_report(res, folder / "diagnosis")
    text = (f"{args.effect}: {res['parameter']} = {res['value']:.3g} +- "
            f"{res['value_se']:.2g}; weighted RMSE {res['weighted_rmse_before']:.2f} -> "
            f"{res['weighted_rmse_after']:.2f} ({res['evaluations']} evaluations, "
            f"{res['runs_computed']} virtual tests)\n"
            f"report: {paths['report']}\ntable: {paths['table']}\n"
            f"figures: {', '.join(paths['figures'])}")
    _emit(args, text, dict(res, **paths))
    return 0


def _plot(args):
    from pathlib import Path
    from pipeline.analysis import anisotropy_comparison_figure
    from pipeline.report import write_report
    path, ds = _results(args.results)
    others = [_results(name) for name in args.against or []]
    out = Path(args.out or path.parent)
    try:
        figures = write_report(ds, out)
        if others:
            tagged = [(d.attrs.get("resolution", p.stem), d) for p, d in [(path, ds), *others]]
            figures["comparison_figure"] = str(anisotropy_comparison_figure(
                tagged, out / "anisotropy_comparison.png"))
    except (OSError, ValueError) as err:
        raise InputError(f"{path.name} is not a study dataset: {err}") from None
    _emit(args, "\n".join(f"{k}: {v}" for k, v in figures.items()), figures)
    return 0


def _study_command(sub, name, help, results_out=True):
    """A subcommand on a study script, with the options every such command has."""
    cmd = sub.add_parser(name, help=help)
    cmd.add_argument("study")
    cmd.add_argument("--resolution", help="tiny, quick or paper (default: the study's)")
    cmd.add_argument("--workers", type=int, help="local worker processes (default 2)")
    cmd.add_argument("--scheduler", help="address of an existing dask scheduler "
                     "(or set DEM_SCHEDULER)")
    if results_out:
        cmd.add_argument("--out", help="results folder (default results/)")
    cmd.add_argument("--json", action="store_true")
    return cmd


def build_parser():
    p = _Parser(prog="dem-study", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = _study_command(sub, "run", "run a parameter study")
    run.add_argument("--no-progress", action="store_true", help="no progress line")
    run.add_argument("--no-calibration", action="store_true",
                     help="sweep the material as written, even if the study names "
                     "calibration data")
    run.set_defaults(func=_run)
    cal = _study_command(sub, "calibrate", "calibrate a study's material on its lab data "
                         "(saved, then used by run)")
    cal.add_argument("--force", action="store_true", help="recalibrate even if a saved "
                     "calibration from the same inputs exists")
    cal.set_defaults(func=_calibrate)
    cmp_ = sub.add_parser("compare", help="model versus measurements: residuals, z-scores, "
                          "metrics and a where-it-fails figure")
    cmp_.add_argument("results", help="a study's netCDF")
    cmp_.add_argument("--measurements", required=True, help="measurements CSV")
    cmp_.add_argument("--default-std", type=float, default=0.05,
                      help="relative std for rows without one (default 0.05)")
    cmp_.add_argument("--out", help="folder (default: compare/ beside the netCDF)")
    cmp_.add_argument("--json", action="store_true")
    cmp_.set_defaults(func=_compare)
    syn = _study_command(sub, "synthesize", "measurements made by the model with a hidden "
                         "effect and noise", results_out=False)
    syn.add_argument("--effect", help="hidden effect (default: none)")
    syn.add_argument("--param", action="append", help="effect parameter NAME=VALUE")
    syn.add_argument("--noise", type=float, default=0.03, help="relative noise (default 0.03)")
    syn.add_argument("--seed", type=int, default=0)
    syn.add_argument("--out", required=True, help="measurements CSV to write")
    syn.add_argument("--angles", help="measure at these angles only [deg], e.g. 0,30,60,90 "
                     "(default: the study's)")
    syn.add_argument("--confinements", help="measure at these confinements only [MPa]")
    syn.add_argument("--tests", help="measure these tests only, e.g. ucs,brazilian")
    syn.add_argument("--workdir", help="results folder (default results/)")
    syn.add_argument("--no-progress", action="store_true")
    syn.set_defaults(func=_synthesize)
    dia = _study_command(sub, "diagnose", "which physical effect is missing: rank the "
                         "effects library against the measurements")
    dia.add_argument("--measurements", required=True)
    dia.add_argument("--effects", help="comma-separated candidates (default: all)")
    dia.set_defaults(func=_diagnose)
    imp = _study_command(sub, "improve", "add an effect, fit it with the calibration "
                         "knobs, re-run, and show the error before and after")
    imp.add_argument("--measurements", required=True)
    imp.add_argument("--effect", required=True)
    imp.set_defaults(func=_improve)
    plot = sub.add_parser("plot", help="anisotropy curves, table and stress-strain figures "
                          "of a study's netCDF")
    plot.add_argument("results")
    plot.add_argument("--out", help="folder for the figures (default: beside the file)")
    plot.add_argument("--against", action="append", metavar="OTHER.nc",
                      help="also draw anisotropy_comparison.png: this study's curves over "
                           "the other's (e.g. another resolution); repeatable")
    plot.add_argument("--json", action="store_true")
    plot.set_defaults(func=_plot)
    eff = sub.add_parser("effects", help="list the effects library: physics, parameters "
                         "(units, bounds, off-values) and references")
    eff.add_argument("--json", action="store_true")
    eff.set_defaults(func=_effects)
    one = sub.add_parser("test-one", help="run one virtual test and print its properties")
    one.add_argument("--test", required=True, help="ucs, triaxial or brazilian")
    one.add_argument("--angle", required=True, type=float, help="layering angle [deg], 0-90")
    one.add_argument("--confinement", type=float, default=0.0, help="sigma_3 [MPa]")
    one.add_argument("--packing", type=int, default=0, help="packing (arrangement) index")
    one.add_argument("--resolution", default="quick", help="tiny, quick or paper")
    one.add_argument("--figure", help="write the failure / stress-strain figure (PNG)")
    one.add_argument("--json", action="store_true")
    one.set_defaults(func=_test_one)
    return p


def main(argv=None):
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except InputError as err:
        sys.stderr.write(f"error: {err}\n")
        return 2
