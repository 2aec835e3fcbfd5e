"""Study wall time with 1 and 2 local workers on a quick-resolution grid.

Reports wall times, the speed-up, and the scheduling overhead as a share of
task time: (wall x workers - sum of task times) / sum of task times, where a
task's time includes its genesis and set-up; once with and once without the
one-off start of the local cluster (timed separately).

Usage: python benchmarks/study_scaling.py [--workers 1 2] [--json]
"""
import argparse
import json
from pathlib import Path
import tempfile
import time

from pipeline.workflow.study import run_study
from pipeline.run.scheduler import open_client
from pipeline.spec.study import validate_study
from pipeline.run.cache import read_cached

BONDS = dict(tensile_strength_mpa=12.0, cohesion_mpa=60.0, friction_angle_deg=30.0,
             friction=0.5, bonded_fraction=0.9)
ROCK = dict(BONDS, emod_gpa=40.0, kratio=2.0)
INTERFACE = dict(BONDS, cohesion_mpa=40.0, normal_stiffness_gpa_per_m=5e4,
                 shear_stiffness_gpa_per_m=2.5e4)
GRID = dict(name="scaling", material=dict(mica_mica=ROCK, quartz_quartz=ROCK,
                                          mica_quartz=INTERFACE,
                                          installation_gap_ratio=0.1),
            angles_deg=[0, 30, 60, 90], confinements_mpa=[0], packings=2,
            tests=["ucs", "brazilian"], resolution="quick")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    study = validate_study(GRID)
    out = {}
    for n in args.workers:
        t0 = time.perf_counter()
        client, cluster = open_client(n)
        client.wait_for_workers(n)
        startup = time.perf_counter() - t0
        client.close()
        cluster.close()
        with tempfile.TemporaryDirectory() as d:
            s = run_study(study, d, workers=n, progress=False)
            cache = Path(d) / study.name / "tasks"
            task_time = sum(read_cached(cache, f.stem)["record"]["task_time_s"]
                            for f in cache.glob("*.npz"))
        overhead = (s["wall_time_s"] * n - task_time) / task_time
        running = ((s["wall_time_s"] - startup) * n - task_time) / task_time
        out[n] = dict(wall_time_s=s["wall_time_s"], task_time_s=task_time,
                      cluster_start_s=startup, overhead_share=overhead,
                      overhead_share_after_start=running, tasks=s["tasks"])
        print(f"{n} worker(s): {s['tasks']} tests in {s['wall_time_s']:.1f} s "
              f"(sum of task times {task_time:.1f} s, overhead {100 * overhead:.1f} %; "
              f"cluster start {startup:.1f} s, overhead after it {100 * running:.1f} %)",
              flush=True)
    if 1 in out and 2 in out:
        out["speedup"] = out[1]["wall_time_s"] / out[2]["wall_time_s"]
        print(f"speed-up on 2 workers: {out['speedup']:.2f}")
    if args.json:
        print(json.dumps(out))


if __name__ == "__main__":
    main()
