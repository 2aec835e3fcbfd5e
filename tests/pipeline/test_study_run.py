"""The pipeline end to end on the tiny study: cache and resume, a real dask
cluster, a lost worker, interruption, corruption, failures as data."""
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import xarray as xr

from pipeline.run.sweep import study_tasks
from pipeline.workflow.study import run_study
from pipeline.run.scheduler import compute, open_client
from pipeline.run.tasks import run_task
from conftest import STUDY

PROPS = ("peak_stress", "youngs_modulus", "poisson_ratio", "tensile_strength", "cohesion",
         "friction_angle", "crack_count")


def _values(path):
    with xr.open_dataset(path) as ds:
        return {k: ds[k].values.copy() for k in PROPS}


def _same(a, b):
    return all(np.array_equal(a[k], b[k], equal_nan=True) for k in PROPS)


def test_end_to_end_then_nothing_recomputed(tiny_study, local_run):
    out, first = local_run
    assert first["tasks"] == 6 and first["computed"] == 6 and first["failed"] == 0
    with xr.open_dataset(first["output"]) as ds:
        assert (ds.status.values == 0).all() and (ds.brazilian_status.values == 0).all()
        assert np.isfinite(ds.peak_stress).all() and np.isfinite(ds.tensile_strength).all()
        # the central cracks at the peak are some of the disc's cracks
        central = ds.brazilian_central_cracks.values
        total = ds.brazilian_crack_count.sum("crack_kind").values
        assert (central >= 0).all() and (central <= total).all()
        # physics sanity: confinement raises strength at both angles
        assert (ds.peak_stress.sel(confinement=4.0) > ds.peak_stress.sel(confinement=0.0)).all()
        # the summary says how well the default membrane held sigma_3 in the two
        # triaxial tests: to the pressure itself
        err = ds.confinement_error.sel(confinement=4.0).values.ravel()
        drift = first["confinement_drift"]
        assert drift["tests"] == 2 and drift["boundary"] == "membrane"
        assert drift["above_tolerance"] == 0 and err.max() < 1e-6
        assert drift["max_pct"] == np.float64(100 * err.max())
        # every compression test has its crack thresholds, in the order rock has them
        ci, cd = ds.crack_initiation_stress.values, ds.crack_damage_stress.values
        assert (0 < ci).all() and (ci < cd).all() and (cd <= ds.peak_stress.values).all()
        assert ds.crack_initiation_stress.attrs["units"] == "MPa"
    for name in ("anisotropy_figure", "stress_strain_figure", "failure_modes_figure"):
        assert Path(first["figures"][name]).read_bytes()[:4] == b"\x89PNG"
    # a coarser resolution than the paper's writes beside the study folder's
    # paper results, not over them; the cache stays shared
    assert Path(first["output"]) == out / "tiny_study" / "tiny" / "tiny_study.nc"
    assert (out / "tiny_study" / "tasks").is_dir()
    again = run_study(tiny_study, out, workers=2, progress=False)
    assert again["computed"] == 0 and again["cached"] == 6
    assert _same(_values(first["output"]), _values(again["output"]))


def test_external_scheduler_gives_identical_numbers(tiny_study, local_run, dask_cluster,
                                                     tmp_path):
    remote = run_study(tiny_study, tmp_path / "remote", scheduler=dask_cluster.address,
                       progress=False)
    assert remote["computed"] == 6
    assert _same(_values(local_run[1]["output"]), _values(remote["output"]))


def test_killing_a_worker_loses_and_duplicates_nothing(tiny_study, local_run, dask_cluster,
                                                       tmp_path):
    out = tmp_path / "killed"
    cache = out / tiny_study.name / "tasks"
    victim = dask_cluster.workers[0]

    def kill_when_running():
        while not (cache.exists() and any(cache.glob("*.npz"))):
            time.sleep(0.05)
        victim.send_signal(signal.SIGKILL)

    killer = threading.Thread(target=kill_when_running, daemon=True)
    killer.start()
    summary = run_study(tiny_study, out, scheduler=dask_cluster.address, progress=False)
    killer.join(timeout=60)
    assert victim.poll() is not None                 # the worker really died mid-study
    assert summary["tasks"] == 6 and summary["failed"] == 0
    assert len(list(cache.glob("*.npz"))) == 6       # each point exactly once
    assert _same(_values(local_run[1]["output"]), _values(summary["output"]))


def _cli(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "pipeline", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def test_interrupted_cli_resumes_with_only_the_missing_tasks(tmp_path):
    out = tmp_path / "cli"
    cache = out / "tiny_study" / "tasks"
    proc = _cli("run", str(STUDY), "--out", str(out), "--workers", "1", "--no-progress")
    while proc.poll() is None and not (cache.exists() and len(list(cache.glob("*.npz"))) >= 2):
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    done = len(list(cache.glob("*.npz")))
    assert proc.returncode == 130, err
    assert 2 <= done < 6 and "resume" in err
    again = _cli("run", str(STUDY), "--out", str(out), "--json", "--no-progress")
    stdout, err = again.communicate(timeout=600)
    summary = json.loads(stdout)
    assert summary["cached"] == done and summary["computed"] == 6 - done


def test_corrupt_task_file_is_detected_and_recomputed(tiny_study, local_run, tmp_path):
    out, first = local_run
    cache = out / tiny_study.name / "tasks"
    victim = sorted(cache.glob("*.npz"))[0]
    data = victim.read_bytes()
    victim.write_bytes(data[: len(data) // 2])        # truncated, as by a crash
    again = run_study(tiny_study, out, workers=1, progress=False)
    assert again["computed"] == 1 and again["cached"] == 5
    assert _same(_values(first["output"]), _values(again["output"]))


def test_unstable_task_is_a_failed_point_and_the_rest_finish(tiny_study):
    tasks = study_tasks(tiny_study)
    bad = sorted(tasks)[0]
    tasks[bad] = dict(tasks[bad], spec=dict(tasks[bad]["spec"], timestep_scale=8.0))
    direct = run_task(tasks[bad])
    assert direct["status"] == "failed" and direct["reason"].startswith("unstable")
    got = {}
    client, cluster = open_client(2)
    try:
        compute(client, tasks, lambda tid, p: got.setdefault(tid, p))
    finally:
        client.close()
        cluster.close()
    assert got[bad]["status"] == "failed" and "unstable" in got[bad]["reason"]
    assert all(p["status"] == "ok" for tid, p in got.items() if tid != bad)


def test_plot_command_redraws_the_figures(local_run, tmp_path):
    out = subprocess.run([sys.executable, "-m", "pipeline", "plot", local_run[1]["output"],
                          "--out", str(tmp_path), "--json"], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    figures = json.loads(out.stdout)
    with open(figures["anisotropy_table"]) as f:
        header = f.readline()
    assert header.startswith("rank,property,units,min,angle_of_min")
    assert Path(figures["anisotropy_figure"]).stat().st_size > 10_000
    both = subprocess.run([sys.executable, "-m", "pipeline", "plot", local_run[1]["output"],
                           "--against", local_run[1]["output"], "--out", str(tmp_path),
                           "--json"], capture_output=True, text=True, timeout=300)
    assert both.returncode == 0, both.stderr
    drawn = json.loads(both.stdout)
    assert Path(drawn["comparison_figure"]).read_bytes()[:4] == b"\x89PNG"
    missing = subprocess.run([sys.executable, "-m", "pipeline", "plot", local_run[1]["output"],
                              "--against", str(tmp_path / "other.nc")],
                             capture_output=True, text=True, timeout=120)
    assert missing.returncode == 2 and "other.nc" in missing.stderr
    bad = subprocess.run([sys.executable, "-m", "pipeline", "plot", str(tmp_path / "no.nc")],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


def test_netcdf_round_trip_and_units(local_run):
    path = local_run[1]["output"]
    with xr.open_dataset(path) as ds:
        loaded = ds.load()
    again = path + ".copy.nc"
    loaded.to_netcdf(again)
    with xr.open_dataset(again) as back:
        xr.testing.assert_identical(loaded, back.load())
    os.remove(again)
    for name, var in loaded.data_vars.items():
        assert "units" in var.attrs and "long_name" in var.attrs, name
    study = json.loads(loaded.attrs["study"])
    assert study["name"] == "tiny_study" and loaded.attrs["resolution"] == "tiny"
    assert len(loaded.attrs["git_commit"]) >= 7 and loaded.attrs["model_version"]


def test_study_with_an_unstable_task_finishes_and_reports_it(tiny_study, tmp_path,
                                                             monkeypatch):
    import pipeline.run.sweep as sweep
    from pipeline.workflow.study import run_study
    honest = sweep.study_tasks

    def with_one_unstable(study):
        tasks = honest(study)
        bad = sorted(tasks)[0]
        tasks[bad] = dict(tasks[bad], spec=dict(tasks[bad]["spec"], timestep_scale=8.0))
        return tasks

    monkeypatch.setattr(sweep, "study_tasks", with_one_unstable)
    summary = run_study(tiny_study, tmp_path, workers=2, progress=False)
    assert summary["tasks"] == 6 and summary["failed"] == 1
    assert summary["failures"][0]["reason"].startswith("unstable")
    with xr.open_dataset(summary["output"]) as ds:
        status = np.concatenate([ds.status.values.ravel(), ds.brazilian_status.values.ravel()])
        assert sorted(status.tolist()) == [0, 0, 0, 0, 0, 1]
        assert json.loads(ds.attrs["failures"])[0]["reason"].startswith("unstable")
