import json
import os
from pathlib import Path
import subprocess
import sys
import time

import pytest

STUDY = Path(__file__).parent / "studies" / "tiny_study.py"
BIN = Path(sys.executable).parent
# a calibration's lab values at 0 deg, and the measurements file that gives them
LAB = dict(ucs=60.0, youngs_modulus=33.0, cohesion=11.0, friction_angle=53.0,
           tensile_strength=6.65)
MEASURED = """test,angle_deg,confinement_mpa,quantity,value,std
ucs,0,0,peak_stress,60,
ucs,0,0,youngs_modulus,33,
triaxial,0,4,peak_stress,100,
brazilian,0,,tensile_strength,6.65,
envelope,0,,cohesion,11,
envelope,0,,friction_angle,53,
"""


@pytest.fixture(scope="session")
def tiny_study():
    from pipeline.spec.study import load_study
    return load_study(STUDY)


@pytest.fixture(scope="session")
def local_run(tiny_study, tmp_path_factory):
    """The tiny study run once on the default LocalCluster."""
    from pipeline.workflow.study import run_study
    out = tmp_path_factory.mktemp("local")
    summary = run_study(tiny_study, out, workers=2, progress=False)
    return out, summary


class DaskCluster:
    """A real `dask scheduler` and `dask worker` processes on localhost."""

    def __init__(self, folder, n_workers=2):
        self.file = Path(folder) / "scheduler.json"
        dask = str(BIN / "dask")
        env = dict(os.environ, DASK_DISTRIBUTED__WORKER__DAEMON="False")
        self.scheduler = subprocess.Popen(
            [dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
             "--scheduler-file", str(self.file)], stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, env=env)
        for _ in range(300):
            if self.file.exists() and self.file.stat().st_size > 0:
                break
            time.sleep(0.1)
        self.address = json.loads(self.file.read_text())["address"]
        self.workers = [subprocess.Popen(
            [dask, "worker", "--scheduler-file", str(self.file), "--nthreads", "1",
             "--no-nanny", "--no-dashboard", "--host", "127.0.0.1"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
            for _ in range(n_workers)]
        from dask.distributed import Client
        with Client(self.address, timeout="60s") as c:
            c.wait_for_workers(n_workers, timeout=120)

    def close(self):
        for p in self.workers + [self.scheduler]:
            if p.poll() is None:
                p.terminate()
        for p in self.workers + [self.scheduler]:
            try:
                p.wait(timeout=3)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


@pytest.fixture
def dask_cluster(tmp_path):
    cluster = DaskCluster(tmp_path)
    yield cluster
    cluster.close()


def saved_calibration(tmp_path, model, **fields):
    """(script, results folder, study) of the tiny study at 0 deg with a
    calibration on MEASURED saved as having given ``model``, so that nothing
    has to run for it; ``fields`` go into the saved result."""
    from pipeline.calibrate import saved
    from pipeline.spec.study import load_study
    (tmp_path / "lab.csv").write_text(MEASURED)
    path = copy_study(tmp_path, calibration=dict(measurements="lab.csv"), angles_deg=[0],
                      tests=["ucs", "brazilian"], confinements_mpa=[0])
    study = load_study(path)
    out = tmp_path / "results"
    saved.save(dict(resolution=study.resolution, knobs={}, material=study.material,
                    lab=LAB, model=model, key=saved.calibration_key(study), jacobians={},
                    runs_computed=0, runs_cached=0, evaluations=0, wall_time_s=0.0,
                    **fields), out / study.name)
    return path, out, study


def copy_study(tmp_path, template=STUDY, **changes):
    """The tiny study script (or ``template``) with some fields changed."""
    text = Path(template).read_text()
    extra = "".join(f"STUDY[{k!r}] = {v!r}\n" for k, v in changes.items())
    path = tmp_path / "study.py"
    path.write_text(text + extra)
    return path
