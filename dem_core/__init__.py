"""numba 2D flat-joint DEM engine for layered rock (numpy + numba only)."""
__version__ = "0.1.0"
# Bumped whenever a change alters simulated numbers; part of every task id, so
# cached results of an older model are never reused.
MODEL_VERSION = "fj2d-3"   # 2: the Brazilian test ends only after a central crack;
#                            3: timestep safety 1.0 (was 0.8)
