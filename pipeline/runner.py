"""Run a whole study: tasks from the grid, cache/resume, dask, the Dataset."""
from pathlib import Path
import signal
import time

from pipeline.dataset import build_dataset, write_netcdf
from pipeline.report import write_report
from pipeline.scheduler import Progress, compute, open_client
from pipeline.tasks import make_task, read_cached, task_id, write_cached
from pipeline.virtual_test import TestSpec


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
                spec = TestSpec(test=test, angle_deg=angle, confinement_mpa=c, packing=k,
                                resolution=study.resolution,
                                mica_thickness_mm=study.mica_thickness_mm,
                                quartz_thickness_mm=study.quartz_thickness_mm,
                                platen_speed=study.platen_speed, seed_base=study.seed,
                                radii_mm=study.radii_mm)
                task = make_task(spec, study.material)
                out[task_id(task)] = task
    return out


def output_dir(study, out=None):
    return Path(out or "results") / study.name


def run_study(study, out=None, workers=2, scheduler=None, progress=True):
    """Run (or resume) a study; returns a summary dict.

    Finished tasks are cached as they arrive, so an interrupted study resumes
    with only the missing tasks. Raises KeyboardInterrupt after saving what
    finished when interrupted (SIGINT or SIGTERM).
    """
    t0 = time.perf_counter()
    folder = output_dir(study, out)
    cache = folder / "tasks"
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
        old = signal.signal(signal.SIGTERM, _raise_interrupt)
        client, cluster = open_client(workers, scheduler)
        try:
            compute(client, missing, keep, Progress(len(missing), enabled=progress))
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
            signal.signal(signal.SIGTERM, old)
    ds = build_dataset(study, [(t["spec"], payloads[tid]) for tid, t in tasks.items()])
    path = write_netcdf(ds, folder / f"{study.name}.nc")
    ucs = [(t["spec"]["angle_deg"], payloads[tid]) for tid, t in tasks.items()
           if t["spec"]["test"] == "ucs" and t["spec"]["packing"] == 0
           and payloads[tid] is not None and payloads[tid]["status"] == "ok"]
    figures = write_report(ds, folder, sorted(ucs, key=lambda x: x[0]))
    failures = [dict(test=t["spec"]["test"], angle_deg=t["spec"]["angle_deg"],
                     confinement_mpa=t["spec"]["confinement_mpa"],
                     packing=t["spec"]["packing"], reason=payloads[tid]["reason"])
                for tid, t in tasks.items()
                if payloads[tid] is not None and payloads[tid]["status"] != "ok"]
    return dict(study=study.name, resolution=study.resolution, tasks=len(tasks),
                computed=computed, cached=n_cached, failed=len(failures), failures=failures,
                output=str(path), figures=figures, wall_time_s=time.perf_counter() - t0)


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")
