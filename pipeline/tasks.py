"""Task units: one virtual test of one specimen, keyed by a hash of its spec.

A task is a plain dict ``{"spec": TestSpec fields, "material": user-unit
material, "effects": {effect: {parameter: value}}}``, so it pickles cheaply to any dask worker. ``run_task`` is pure:
same task, same payload. Failures are data: an unstable or crashed run returns
status "failed" with its reason.
"""
from dataclasses import asdict
from functools import lru_cache
import hashlib
import io
import json
import os
from pathlib import Path
import time
import traceback

import numpy as np

import dem_core
from dem_core import MODEL_VERSION
from dem_core.effects import check_effects
from pipeline import virtual_test as vt
from pipeline.materials import to_material

CURVE_KEYS = ("axial_strain", "axial_stress", "lateral_strain", "lateral_stress", "cracks")


def make_task(spec, material, effects=None):
    """The task dict; ``effects`` ({name: {parameter: value}}) are validated and
    stored with every parameter explicit, so equal models hash equal."""
    spec.validate()
    return {"spec": asdict(spec), "material": material,
            "effects": check_effects(effects or {})}


@lru_cache(maxsize=1)
def code_digest():
    """Hash of every source that shapes a task's numbers: the engine and the
    pipeline modules a task runs. A cached result is reused only by the code
    that made it, whether or not someone remembered to bump MODEL_VERSION."""
    here = Path(__file__).parent
    files = sorted(Path(dem_core.__file__).parent.rglob("*.py"))
    files += [here / f for f in ("virtual_test.py", "properties.py", "materials.py",
                                 "resolution.py", "tasks.py")]
    h = hashlib.sha256()
    for f in files:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def task_id(task):
    blob = json.dumps({"task": task, "model": MODEL_VERSION, "code": code_digest()},
                      sort_keys=True, default=list)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def spec_of(task):
    s = dict(task["spec"])
    s["radii_mm"] = tuple(s["radii_mm"])
    return vt.TestSpec(**s)


@lru_cache(maxsize=8)
def _packing(key):
    # one worker process reuses a packing across the angles and tests it runs
    return vt.make_packing_from_key(key)


def run_task(task):
    """Run one task; returns a payload dict (record, curves, failure picture)."""
    spec = spec_of(task)
    t0 = time.perf_counter()
    try:
        material = to_material(task["material"])
        rec, res = vt.run(spec, material, _packing(vt.packing_key(spec)),
                          task.get("effects"))
    except Exception as err:     # failures are data; the study goes on
        kind = "unstable" if isinstance(err, vt.SimulationUnstable) else type(err).__name__
        return {"status": "failed", "reason": f"{kind}: {err}",
                "traceback": traceback.format_exc(limit=4), "spec": task["spec"]}
    h = res.history
    arrays = {f"curve_{k}": np.asarray(h[k], float) for k in CURVE_KEYS}
    arrays.update(final_pos=res.final["pos"], final_rad=res.final["rad"],
                  final_label=res.final["label"])
    arrays.update({f"crack_{k}": v for k, v in res.cracks.items()})
    rec["task_time_s"] = time.perf_counter() - t0      # genesis and set-up included
    return {"status": "ok", "record": rec, "arrays": arrays, "spec": task["spec"]}


# ----------------------------------------------------------------- the cache
def cache_path(cache_dir, tid):
    return Path(cache_dir) / f"{tid}.npz"


def write_cached(cache_dir, tid, payload):
    """Atomic write: a reader sees the whole file or none."""
    cache_dir = Path(cache_dir)
    cache_dir.mkdir(parents=True, exist_ok=True)
    meta = {k: v for k, v in payload.items() if k != "arrays"}
    blob = json.dumps(meta, sort_keys=True, default=_plain)
    arrays = dict(payload.get("arrays", {}))
    arrays["meta"] = np.frombuffer(blob.encode(), np.uint8)
    arrays["meta_sha256"] = np.frombuffer(hashlib.sha256(blob.encode()).digest(), np.uint8)
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    tmp = cache_dir / f".{tid}.{os.getpid()}.tmp"
    with open(tmp, "wb") as f:
        f.write(buf.getvalue())
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, cache_path(cache_dir, tid))


def read_cached(cache_dir, tid):
    """The cached payload, or None if missing, truncated or corrupt."""
    path = cache_path(cache_dir, tid)
    if not path.exists():
        return None
    try:
        with np.load(path) as z:
            blob = z["meta"].tobytes()
            if hashlib.sha256(blob).digest() != z["meta_sha256"].tobytes():
                return None
            payload = json.loads(blob)
            payload["arrays"] = {k: z[k] for k in z.files if k not in ("meta", "meta_sha256")}
    except Exception:      # any unreadable file is recomputed, never trusted
        return None
    return payload


def _plain(v):
    if hasattr(v, "item"):
        return v.item()
    if isinstance(v, tuple):
        return list(v)
    raise TypeError(f"not JSON serialisable: {type(v)}")
