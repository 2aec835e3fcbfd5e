"""Task units: one virtual test of one specimen, keyed by a hash of its inputs.

A task is a dict ``{"spec": TestSpec fields, "model": dem_core Model}``: the
spec's fields are plain values and the model a small frozen value, so a task
pickles cheaply to any dask worker and hashes to the same id wherever it is
made. ``run_task`` is pure: same task, same payload. Failures are data: an
unstable or crashed run returns status "failed" with its reason.
"""
from dataclasses import asdict
import hashlib
import json
import time
import traceback

import numpy as np

from dem_core import MODEL_VERSION
from pipeline.run import experiment
from pipeline.run.digests import task_digest
from pipeline.run.packings import packing
from pipeline.spec.points import TestSpec

CURVE_KEYS = ("axial_strain", "axial_stress", "lateral_strain", "lateral_stress", "cracks")


def make_task(spec, model):
    """The task of running ``spec`` (a TestSpec) on ``model`` (a dem_core Model,
    whose effects carry every parameter explicit, so equal models hash equal)."""
    return {"spec": asdict(spec), "model": model}


def task_id(task):
    model = task["model"]
    inputs = {"spec": task["spec"], "material": asdict(model.material),
              "effects": model.effect_values()}
    blob = json.dumps({"task": inputs, "model": MODEL_VERSION,
                       "code": task_digest(inputs["effects"])},
                      sort_keys=True, default=list)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def spec_of(task):
    s = dict(task["spec"])
    s["radii_mm"] = tuple(s["radii_mm"])
    return TestSpec(**s)


def run_task(task):
    """Run one task; returns a payload dict (record, curves, failure picture,
    and the model version and code digest that made it)."""
    made_by = {"model_version": MODEL_VERSION,
               "code_digest": task_digest(task["model"].effect_values())}
    spec = spec_of(task)
    t0 = time.perf_counter()
    try:
        rec, res = experiment.run(spec, task["model"],
                                  packing(experiment.packing_key(spec)))
    except Exception as err:     # failures are data; the study goes on
        kind = ("unstable" if isinstance(err, experiment.SimulationUnstable)
                else type(err).__name__)
        return {"status": "failed", "reason": f"{kind}: {err}",
                "traceback": traceback.format_exc(limit=4), "spec": task["spec"], **made_by}
    h = res.history
    arrays = {f"curve_{k}": np.asarray(h[k], float) for k in CURVE_KEYS}
    arrays.update(final_pos=res.final["pos"], final_rad=res.final["rad"],
                  final_label=res.final["label"])
    arrays.update({f"crack_{k}": v for k, v in res.cracks.items()})
    rec["task_time_s"] = time.perf_counter() - t0      # genesis and set-up included
    return {"status": "ok", "record": rec, "arrays": arrays, "spec": task["spec"], **made_by}
