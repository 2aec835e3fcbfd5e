"""Run a whole study: tasks from the grid, cache/resume, dask, the Dataset."""
import json
from pathlib import Path
import signal
import sys
import time

from pipeline.calibration import calibration_table, ensure_calibrated, finest_first
from pipeline.dataset import build_dataset, write_netcdf
from pipeline.report import write_report
from pipeline.scheduler import LazyClient, Progress, compute
from pipeline.tasks import make_task, read_cached, task_id, write_cached


def study_tasks(study):
    """Every virtual test of the grid, as {task id: task}, in a stable order."""
    out = {}
    for k in range(study.packings):
        for angle in study.angles_deg:
            specs = []
            for c in study.confinements_mpa:
                if c == 0 and "ucs" in study.tests:
                    specs.append(("ucs", 0.0))
                elif c > 0 and "triaxial" in study.tests:
                    specs.append(("triaxial", c))
            if "brazilian" in study.tests:
                specs.append(("brazilian", 0.0))
            for test, c in specs:
                task = make_task(study.spec(test, angle, c, k), study.material,
                                 study.effects)
                out[task_id(task)] = task
    return out


def output_dir(study, out=None):
    """The study's folder: its calibrations, task cache and results."""
    return Path(out or "results") / study.name


def sweep_dir(study, folder):
    """Where a sweep's netCDF and figures go: the study folder at the finest
    resolution (the study's answer), a subfolder named after a coarser one, so
    that a quick run never overwrites the paper results beside it."""
    return folder if study.resolution == finest_first()[0] else folder / study.resolution


def run_study(study, out=None, workers=2, scheduler=None, progress=True, calibrate=True,
              log=None, cache=None, base_calibration=None):
    """Run (or resume) a study; returns a summary dict.

    A study that names calibration data is first calibrated (or its saved
    calibration reused) and swept with the calibrated material; ``calibrate=False``
    sweeps the material as written. Finished tasks are cached as they arrive,
    so an interrupted study resumes with only the missing tasks. Raises
    KeyboardInterrupt after saving what finished when interrupted (SIGINT or
    SIGTERM). ``cache`` (default: the study folder's tasks/) may be shared by
    several runs of one study, e.g. variants with effects; ``base_calibration``
    (a results folder) calibrates the study without its effects there and
    sweeps the effects on top, as synthetic data with a hidden effect needs.
    """
    t0 = time.perf_counter()
    folder = output_dir(study, out)
    cache = Path(cache) if cache else folder / "tasks"
    log = log or (lambda msg: sys.stderr.write(msg + "\n"))
    old = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        with LazyClient(workers, scheduler) as client:
            return _run(study, folder, cache, client, progress, calibrate, log, t0,
                        base_calibration)
    finally:
        signal.signal(signal.SIGTERM, old)


def _run(study, folder, cache, client, progress, calibrate, log, t0, base_calibration):
    calibration = None
    if study.calibration and calibrate:
        if base_calibration is not None:
            calibration = ensure_calibrated(study.with_effects({}), base_calibration, client,
                                            log)
        else:
            calibration = ensure_calibrated(study, folder, client, log)
        study = study.with_material(calibration["material"])
    tasks = study_tasks(study)
    payloads = {tid: read_cached(cache, tid) for tid in tasks}
    missing = {tid: t for tid, t in tasks.items() if payloads[tid] is None}
    n_cached = len(tasks) - len(missing)
    computed = 0

    def keep(tid, payload):
        nonlocal computed
        write_cached(cache, tid, payload)
        payloads[tid] = payload
        computed += 1

    if missing:
        compute(client(), missing, keep, Progress(len(missing), enabled=progress))
    ds = build_dataset(study, [(t["spec"], payloads[tid]) for tid, t in tasks.items()])
    if calibration is not None:
        ds.attrs.update(calibration_knobs=json.dumps(calibration["knobs"], sort_keys=True),
                        calibration_errors_pct=json.dumps(
                            {r["quantity"]: round(r["error_pct"], 2)
                             for r in calibration_table(calibration)}))
    results = sweep_dir(study, folder)
    path = write_netcdf(ds, results / f"{study.name}.nc")
    figures = write_report(ds, results)
    failures = [dict(test=t["spec"]["test"], angle_deg=t["spec"]["angle_deg"],
                     confinement_mpa=t["spec"]["confinement_mpa"],
                     packing=t["spec"]["packing"], reason=payloads[tid]["reason"])
                for tid, t in tasks.items()
                if payloads[tid] is not None and payloads[tid]["status"] != "ok"]
    return dict(study=study.name, resolution=study.resolution, tasks=len(tasks),
                computed=computed, cached=n_cached, failed=len(failures), failures=failures,
                output=str(path), figures=figures, wall_time_s=time.perf_counter() - t0,
                calibration=None if calibration is None else dict(
                    knobs=calibration["knobs"], runs_computed=calibration["runs_computed"],
                    table=calibration_table(calibration)))


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")
