"""Measurements made by the model itself, with a hidden effect (or none) and
noise, in the measurements CSV format: data on which the diagnosis loop can be
tested, because the answer is known."""
from dataclasses import replace
import math
from pathlib import Path

import numpy as np
import xarray as xr

from pipeline.calibrate.saved import ensure_calibrated
from pipeline.run.dataset import brazilian_peaks
from pipeline.run.evaluator import Evaluator, packing_values
from pipeline.run.scheduler import LazyClient
from pipeline.spec.measurements import COLUMNS
from pipeline.spec.microparameters import to_model
from pipeline.spec.points import SLENDERNESS, compression_test
from pipeline.spec.quantities import record_key
from pipeline.workflow.study import run_study

# packing seeds from here on are measurements the model has never seen (the
# study's own packings take its first seeds)
UNSEEN = 1000


def unseen(study, specimens, offset=0):
    """``study`` on ``specimens`` packings its model has never run at every
    point, each point's its own (seeds from UNSEEN + ``offset`` on), as a
    lab's specimens are not the model's and its cores are independent."""
    return replace(study, seed=study.seed + UNSEEN + offset, packings=specimens,
                   packing_layout="per_point")


def synthesize(study, effects, noise, seed, out, base, workers=2, scheduler=None,
               progress=True, client=None, replicates=False, shaped=(), grid=True):
    """Run ``study`` with the hidden ``effects`` on the calibration saved in the
    results folder ``base`` (sharing its task cache) and write its packing
    means with noise to the measurements CSV ``out``; with ``replicates``, one
    row per packing instead, each a specimen with its own noise, as a lab
    records them. ``shaped``: further points (Points off the grid, such as
    specimens of another slenderness) measured the same way, their noise
    drawn apart so that the grid's rows are those the design alone gives;
    ``grid=False`` measures those points only. Returns a summary dict. An
    open dask ``client`` is used instead of ``workers`` / ``scheduler``."""
    base = Path(base)
    tag = "_".join(f"{name}_" + "_".join(f"{k}{v:g}" for k, v in sorted(params.items()))
                   for name, params in sorted(effects.items())) or "none"
    rows, computed, dataset = [], 0, None
    with LazyClient(workers, scheduler, client) as lazy:
        if grid:
            summary = run_study(study.with_effects(effects), base / "synthetic" / tag, workers,
                                scheduler, progress=progress, cache=base / "tasks",
                                base_calibration=base, client=lazy)
            with xr.open_dataset(summary["output"]) as ds:
                rows = synthetic_rows(ds.load(), noise, seed, replicates)
            computed, dataset = summary["computed"], summary["output"]
        if shaped:
            extra, n = point_rows(study, effects, shaped, base, replicates, lazy)
            rows += [r + (p,) for r, p in zip(noisy([r[:5] for r in extra], noise, [seed, 1]),
                                              (r[5] for r in extra))]
            computed += n
    note = (f"synthetic measurements of study {study.name} ({study.resolution} resolution): "
            "hidden effect " + (", ".join(
                f"{name} (" + ", ".join(f"{k} = {v:g}" for k, v in params.items()) + ")"
                for name, params in effects.items()) or "none")
            + f", relative noise {noise:g}, seed {seed}, packing seeds from {study.seed}"
            + (", one row per specimen" if replicates else ""))
    path = write_csv(rows, out, note)
    return dict(output=str(path), rows=len(rows), effects=effects, noise=noise, seed=seed,
                dataset=dataset, computed=computed)


def point_rows(study, effects, points, base, replicates, lazy):
    """(rows (test, angle, confinement, quantity, value, slenderness), virtual
    tests computed) of ``study`` with ``effects`` on its calibrated material
    at ``points``, as synthetic_rows gives them for the grid; ``lazy``: the
    LazyClient that runs them."""
    material = ensure_calibrated(study.with_effects({}), base, lazy,
                                 log=lambda msg: None)["material"] \
        if study.calibration else study.material
    ev = Evaluator(study, lazy, Path(base) / "tasks")
    got = ev.run({"rock": to_model(material, effects)}, points)["rock"]
    rows = []
    for p in points:
        for q in measured_quantities(p.test):
            v = packing_values(got[p], record_key(p.test, q))
            conf = math.nan if p.test == "brazilian" else p.confinement_mpa
            rows += [(p.test, float(p.angle_deg), conf, q, float(x), p.slenderness)
                     for x in (v if replicates else [np.nanmean(v)]) if math.isfinite(x)]
    return rows, ev.computed


def measured_quantities(test):
    """What a synthetic compression test reports: a UCS test its peak and its
    modulus, a biaxial test its peak."""
    return ("peak_stress", "youngs_modulus") if test == "ucs" else ("peak_stress",)


def synthetic_rows(ds, noise, seed, replicates=False):
    """Rows (test, angle, confinement, quantity, value, std) from the packing
    means of a study dataset (with ``replicates``, from each packing: one row
    per specimen), each value times (1 + noise x N(0, 1)); std is noise x
    value. Envelope rows are left out: they are fits of the peaks."""
    def values(da):
        return [float(v) for v in da.values] if replicates else [float(da.mean("packing"))]

    rows = []
    for a in ds.angle.values:
        for c in ds.confinement.values:
            test = compression_test(c)
            for q in measured_quantities(test):
                rows += [(test, a, c, q, v) for v in values(ds[q].sel(angle=a, confinement=c))]
        if "tensile_strength" in ds and np.isfinite(brazilian_peaks(ds).sel(angle=a)).any():
            rows += [("brazilian", a, math.nan, "tensile_strength", v)
                     for v in values(brazilian_peaks(ds).sel(angle=a))]
    # a failed virtual test is not a measurement
    return noisy([(test, float(a), c, q, v) for test, a, c, q, v in rows if math.isfinite(v)],
                 noise, seed)


def noisy(rows, noise, seed):
    """Rows (test, angle, confinement, quantity, value) with each value times
    (1 + noise x N(0, 1)) and its std noise x value appended."""
    rng = np.random.default_rng(seed)
    return [(t, a, c, q, v * (1.0 + noise * rng.standard_normal()), noise * v)
            for t, a, c, q, v in rows]


def write_csv(rows, path, header_comment):
    """Rows (test, angle, confinement, quantity, value, std[, slenderness]) as
    a measurements CSV; the slenderness column only when a row has one."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = [f"# {line}" for line in header_comment.splitlines()]
    shaped = any(len(r) > 6 for r in rows)
    lines.append(",".join(COLUMNS + ("slenderness",) * shaped))
    for test, a, c, q, v, s, *shape in rows:
        conf = "" if math.isnan(c) else f"{c:g}"
        slender = f",{shape[0]:g}" if shape and shape[0] != SLENDERNESS else "," * shaped
        lines.append(f"{test},{a:g},{conf},{q},{v:.6g},{s:.4g}{slender}")
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)
    return path
