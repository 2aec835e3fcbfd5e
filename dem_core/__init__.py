"""numba 2D flat-joint DEM engine for layered rock (numpy + numba only)."""
__version__ = "0.1.0"
# Bumped whenever a change alters simulated numbers; part of every task id, so
# cached results of an older model are never reused.
# What each version changed is in CHANGELOG.md.
MODEL_VERSION = "fj2d-5"
