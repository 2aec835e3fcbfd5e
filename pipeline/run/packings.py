"""Packings built once per (shape, size, radii, seed) and kept on disk.

Genesis takes seconds per packing (1.5 s at quick, 5 s at paper), and every
worker process of every study, calibration round and diagnosis would redo the
same few packings. A packing depends on its key and on the engine that packed
it, so the folder is named by a hash of the engine's sources and of the
specimen dimensions: a changed engine packs anew, and an old folder is never
read by new code. ``DEM_PACKING_CACHE`` moves the folder; a cache that cannot
be written costs a genesis, never the study.
"""
from functools import lru_cache
import hashlib
import json
import os
from pathlib import Path

from dem_core.genesis import Packing
from pipeline.run import experiment
from pipeline.run.cache import read_cached, source_digest, write_cached
from pipeline.run.digests import engine_core_files

CACHE_ENV = "DEM_PACKING_CACHE"
_SCALARS = ("shape", "width", "height", "seed", "porosity", "stress", "steps")


@lru_cache(maxsize=1)
def packer_digest():
    """Hash of what shapes a packing: the engine (not the effects, which act on
    a packed specimen) and the specimen dimensions."""
    return source_digest(engine_core_files() + [Path(experiment.__file__)])


def cache_dir():
    root = os.environ.get(CACHE_ENV) or os.path.join(os.path.expanduser("~"), ".cache",
                                                     "dem_core", "packings")
    return Path(root) / packer_digest()


def _name(key):
    shape, rmin, rmax, seed, size = key
    # the exact floats go into the hash; the readable part is for people
    exact = hashlib.sha256(json.dumps(list(key)).encode()).hexdigest()[:12]
    return (f"{shape}-{size * 1e3:.4g}mm-r{rmin * 1e3:.4g}-{rmax * 1e3:.4g}mm-seed{seed}-"
            f"{exact}")


@lru_cache(maxsize=8)
def packing(key):
    """The packing of ``key`` (experiment.packing_key): from this process's
    memory, else from the disk cache, else packed and stored."""
    folder, name = cache_dir(), _name(key)
    payload = read_cached(folder, name)
    if payload is not None and payload.get("key") == list(key):
        a = payload["arrays"]
        return Packing(pos=a["pos"], rad=a["rad"], center=a["center"],
                       **{k: payload[k] for k in _SCALARS})
    p = experiment.make_packing_from_key(key)
    meta = {k: getattr(p, k) for k in _SCALARS}
    try:
        write_cached(folder, name, {"key": list(key), **meta,
                                    "arrays": dict(pos=p.pos, rad=p.rad, center=p.center)})
    except OSError:
        pass
    return p
