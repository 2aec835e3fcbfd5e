"""Run a whole study: its calibration (loaded or run), the sweep of its grid
with the calibrated material, the netCDF and the report."""
import json
from pathlib import Path
import signal
import sys
import time

from pipeline.analysis.quality import confinement_drift
from pipeline.calibrate.saved import calibration_table, ensure_calibrated, misfits
from pipeline.report.study import write_study_report
from pipeline.run.dataset import write_netcdf
from pipeline.run.scheduler import LazyClient
from pipeline.run.sweep import sweep
from pipeline.spec.measurements import load_measurements
from pipeline.spec.resolution import finest_first


def output_dir(study, out=None):
    """The study's folder: its calibrations, task cache and results, in ``out``
    or else in the study's results root (``Study.results_root``), whatever the
    working directory."""
    return Path(out or study.results_root()) / study.name


def sweep_dir(study, folder):
    """Where a sweep's netCDF and figures go: the study folder at the finest
    resolution (the study's answer), a subfolder named after a coarser one, so
    that a quick run never overwrites the paper results beside it."""
    return folder if study.resolution == finest_first()[0] else folder / study.resolution


def run_study(study, out=None, workers=2, scheduler=None, progress=True, calibrate=True,
              log=None, cache=None, base_calibration=None, client=None):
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
    An open dask ``client`` is used (and left open) instead of ``workers`` /
    ``scheduler``.
    """
    t0 = time.perf_counter()
    folder = output_dir(study, out)
    cache = Path(cache) if cache else folder / "tasks"
    log = log or (lambda msg: sys.stderr.write(msg + "\n"))
    old = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        with LazyClient(workers, scheduler, client) as lazy:
            return _run(study, folder, cache, lazy, progress, calibrate, log, t0,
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
    ds, counts = sweep(study, client, cache, progress)
    if calibration is not None:
        ds.attrs.update(calibration_knobs=json.dumps(calibration["knobs"], sort_keys=True),
                        calibration_errors_pct=json.dumps(
                            {r["quantity"]: round(r["error_pct"], 2)
                             for r in calibration_table(calibration)}),
                        calibration_misfits_pct=json.dumps(misfits(calibration)))
    results = sweep_dir(study, folder)
    path, written = write_netcdf(ds, results / f"{study.name}.nc")
    lab = load_measurements(study.calibration["measurements"]) if study.calibration else None
    figures = write_study_report(ds, results, lab)
    drift = confinement_drift(ds)
    return dict(study=study.name, resolution=study.resolution, **counts,
                output=str(path), output_unchanged=not written, figures=figures,
                confinement_drift=drift and dict(drift, boundary=study.lateral_boundary),
                wall_time_s=time.perf_counter() - t0,
                calibration=None if calibration is None else dict(
                    knobs=calibration["knobs"], runs_computed=calibration["runs_computed"],
                    table=calibration_table(calibration), misfits=misfits(calibration),
                    holdout=calibration.get("holdout")))


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")
