"""`cache`: what a study's task cache holds, and clearing it."""
from pipeline.cli.common import InputError, emit, log


def cache_cmd(args):
    from pipeline.run.cache import cache_report
    from pipeline.run.digests import current_digests
    from pipeline.spec.study import load_study
    from pipeline.workflow.study import output_dir
    try:
        study = load_study(args.study)
    except ValueError as err:
        raise InputError(str(err)) from None
    if args.clear and args.clear_stale:
        raise InputError("--clear and --clear-stale: give one (--clear deletes every task)")
    folder = output_dir(study, args.out) / "tasks"
    report = cache_report(folder, current_digests())
    doomed = report["stale"] if args.clear_stale else (
        sorted(folder.glob("*.npz")) if args.clear else [])
    for path in doomed:
        path.unlink()
    if doomed:
        log(f"deleted {len(doomed)} cached task(s)")
    lines = [f"task cache {folder}: {report['files']} tasks, {report['bytes'] / 1e6:.1f} MB"]
    for m in report["makers"]:
        lines.append(f"  {m['files']:6d}  model {m['model_version']}, code {m['code_digest']}"
                     + ("  (this code)" if m["current"] else "  (stale: never reused)"))
    if report["stale"] and not doomed:
        lines.append(f"{len(report['stale'])} stale; `--clear-stale` deletes them")
    emit(args, "\n".join(lines), dict(report, stale=len(report["stale"]), deleted=len(doomed)))
    return 0
