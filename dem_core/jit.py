"""The one place that sets numba's compilation flags for every kernel.

Numba's own threading stays off: dask parallelises across virtual tests, and a
single-threaded kernel keeps results bit-for-bit deterministic.
"""
import numba

# error_model="numpy" drops the Python zero-division checks from the hot loops
# (a division by zero gives inf/nan, which the cycle's stability check catches).
jit = numba.njit(cache=True, nogil=True, error_model="numpy", boundscheck=False)
