"""Calibration of a study's microparameters on lab data at one angle: the
staged fit, its Table 4 comparison and its saved results."""
