"""The one place that sets numba's compilation flags for every kernel.

Numba's own threading stays off: dask parallelises across virtual tests, and a
single-threaded kernel keeps results bit-for-bit deterministic.

Numba invalidates a cached kernel only when its own file changes, not when a
kernel it calls does: after an edit to flat_joint.py the cached cycle would
still run the old flat-joint law. So the cache lives in a folder named by a
hash of every kernel source, and any kernel edit recompiles them all.
"""
import hashlib
import os
from pathlib import Path

import numba


def _kernel_digest():
    h = hashlib.sha256()
    here = Path(__file__).parent
    for path in sorted([Path(__file__), *(here / "kernels").glob("*.py")]):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


CACHE_DIR = os.path.join(os.environ.get("DEM_NUMBA_CACHE") or
                         os.path.join(os.path.expanduser("~"), ".cache", "dem_core"),
                         f"numba-{_kernel_digest()}")
numba.config.CACHE_DIR = CACHE_DIR

_FLAGS = dict(cache=True, nogil=True, boundscheck=False,
              # no Python zero-division checks in the hot loops: a division by
              # zero gives inf/nan, which the cycle's stability check catches
              error_model="numpy")
jit = numba.njit(**_FLAGS)
# Small helpers called per element or per disc: inlined at the numba IR level.
jit_inline = numba.njit(inline="always", **_FLAGS)
