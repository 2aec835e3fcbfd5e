"""A study's grid swept: every virtual test as a task, run or read from the
task cache, gathered into the study Dataset."""
from pipeline.run.dataset import build_dataset
from pipeline.run.scheduler import Progress, run_cached
from pipeline.run.tasks import make_task, task_id
from pipeline.spec.points import points_at


def study_tasks(study):
    """Every virtual test of the grid, as {task id: task}, in a stable order."""
    model = study.model()
    out = {}
    for k in range(study.packings):
        for angle in study.angles_deg:
            for p in points_at(angle, study.confinements_mpa, study.tests):
                task = make_task(study.spec(p.test, p.angle_deg, p.confinement_mpa, k), model)
                out[task_id(task)] = task
    return out


def sweep(study, client, cache, progress=True):
    """Run (or resume) the study's grid with its material as it stands.
    ``client`` is called for the dask client only if a task is not cached.
    Returns (Dataset, summary dict of counts and failed points)."""
    tasks = study_tasks(study)
    payloads, computed = run_cached(client, cache, tasks,
                                    lambda n: Progress(n, enabled=progress))
    ds = build_dataset(study, [(t["spec"], payloads[tid]) for tid, t in tasks.items()])
    failures = [dict(test=t["spec"]["test"], angle_deg=t["spec"]["angle_deg"],
                     confinement_mpa=t["spec"]["confinement_mpa"],
                     packing=t["spec"]["packing"], reason=payloads[tid]["reason"])
                for tid, t in tasks.items() if payloads[tid]["status"] != "ok"]
    return ds, dict(tasks=len(tasks), computed=computed, cached=len(tasks) - computed,
                    failed=len(failures), failures=failures)
