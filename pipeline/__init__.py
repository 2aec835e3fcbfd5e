"""Task units, scheduling, datasets, analysis and the command line around dem_core."""
__version__ = "0.1.0"
