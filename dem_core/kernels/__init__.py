"""Numba kernels: pure functions over arrays, SI units, unit disc thickness."""
