"""The quartz schist with its saved calibration at a resolution, shared by the
benchmark scripts."""
from concurrent.futures import ProcessPoolExecutor
import csv
from pathlib import Path
import sys

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "studies" / "quartz_schist.py"
RESULTS = ROOT / "results" / "quartz_schist"


def study_and_material(resolution):
    """(study at ``resolution``, its calibrated Material); ValueError when no
    up-to-date calibration is saved."""
    from pipeline.calibrate.saved import load_saved
    from pipeline.spec.microparameters import to_material
    from pipeline.spec.study import load_study
    study = load_study(STUDY, resolution)
    saved = load_saved(study, RESULTS)
    if saved is None:
        raise ValueError(f"no up-to-date '{resolution}' calibration of the quartz schist in "
                         f"{RESULTS}: run python -m pipeline calibrate {STUDY.name} "
                         f"--resolution {resolution}")
    return study, to_material(saved["material"])


def with_fracture_energy(material, gf):
    """``material`` with every family's bond fracture energy set to ``gf`` [J/m2]."""
    from dataclasses import replace
    from dem_core.material import FAMILIES
    return replace(material, **{f: replace(getattr(material, f), fracture_energy=gf)
                                for f in FAMILIES})


def require(resolution):
    """Exit 2 with one line when the calibration is missing (before any work)."""
    try:
        study_and_material(resolution)
    except ValueError as err:
        sys.stderr.write(f"error: {err}\n")
        sys.exit(2)


def sweep_parser(doc, name, packings, **lists):
    """The command line of a sweep over paired packings: a float list option
    --key per ``lists`` entry (its default the value), --packings (default
    ``packings``), --resolution, --workers and where its table and figure go
    (results/quartz_schist/``name``.csv/.png)."""
    import argparse
    ap = argparse.ArgumentParser(description=doc,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    for key, default in lists.items():
        ap.add_argument(f"--{key}", type=float, nargs="+", default=default)
    ap.add_argument("--packings", type=int, nargs="+", default=packings)
    ap.add_argument("--resolution", default="quick")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--csv", default=str(RESULTS / f"{name}.csv"))
    ap.add_argument("--figure", default=str(RESULTS / f"{name}.png"))
    return ap


def check_sweep(ap, args):
    """Exit 2 with one line, before any work, where the scatter over
    packings cannot be had or the calibration is missing."""
    if len(args.packings) < 2:
        ap.exit(2, "error: --packings needs at least two packings (the scatter is "
                "over packings)\n")
    require(args.resolution)


def run_jobs(one, jobs, workers, line):
    """[one(job) for job in jobs] on ``workers`` processes, in order, printing
    line(row) for each as it arrives."""
    rows = []
    with ProcessPoolExecutor(workers) as pool:
        for row in pool.map(one, jobs):
            rows.append(row)
            print(line(row), flush=True)
    return rows


def write_rows(rows, path):
    """Rows (dicts with the same keys) as a CSV table."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
