"""The task cache: one finished task per file, written atomically and checked
on reading, so an interrupted study resumes and a corrupt file is recomputed."""
import hashlib
import io
import json
import os
from pathlib import Path

import numpy as np


def source_digest(files):
    """A short hash of the names and contents of ``files``: what a cached
    result was made by."""
    h = hashlib.sha256()
    for f in files:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def cache_path(cache_dir, tid):
    return Path(cache_dir) / f"{tid}.npz"


def write_cached(cache_dir, tid, payload):
    """Atomic write: a reader sees the whole file or none."""
    cache_dir = Path(cache_dir)
    cache_dir.mkdir(parents=True, exist_ok=True)
    meta = {k: v for k, v in payload.items() if k != "arrays"}
    blob = json.dumps(meta, sort_keys=True, default=json_default)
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


def cache_report(cache_dir, current_digests):
    """What a task cache holds: files, bytes, and per (model version, code
    digest) the count; ``stale`` lists the files made by other code (a digest
    not among ``current_digests``), which no task id of this code can reach (a
    digest is part of the id)."""
    files = sorted(Path(cache_dir).glob("*.npz")) if Path(cache_dir).is_dir() else []
    makers, stale = {}, []
    for path in files:
        meta = _meta(path)
        version = meta.get("model_version", "unrecorded") if meta else "unreadable"
        digest = meta.get("code_digest", "unrecorded") if meta else "unreadable"
        makers[(version, digest)] = makers.get((version, digest), 0) + 1
        if digest not in current_digests:
            stale.append(path)
    return dict(folder=str(cache_dir), files=len(files),
                bytes=sum(p.stat().st_size for p in files),
                makers=[dict(model_version=v, code_digest=d, files=n,
                             current=d in current_digests)
                        for (v, d), n in sorted(makers.items())],
                stale=stale)


def _meta(path):
    try:
        with np.load(path) as z:
            return json.loads(z["meta"].tobytes())
    except Exception:      # unreadable: reported as such, and stale
        return None


def json_default(v):
    """``json.dumps``' fallback for numpy values: the Python number they hold."""
    if hasattr(v, "item"):
        return v.item()
    raise TypeError(f"not JSON serialisable: {type(v)}")
