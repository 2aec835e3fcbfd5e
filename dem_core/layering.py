"""Mica / quartz bands at a layering angle.

Angle convention: the dip of the layering planes from the horizontal, with the
load vertical. 0 deg = horizontal bands (layers perpendicular to the load),
90 deg = vertical bands (layers parallel to the load).
"""
import math

import numpy as np

from dem_core.material import MICA, QUARTZ


def band_normal(angle_deg):
    """Unit normal of the layering planes, m = (-sin a, cos a)."""
    a = math.radians(angle_deg)
    return np.array([-math.sin(a), math.cos(a)])


def band_coordinate(points, center, angle_deg):
    """Signed distance of points across the layering, measured from ``center``."""
    return (np.asarray(points, float) - center) @ band_normal(angle_deg)


def assign_labels(pos, center, angle_deg, mica_thickness, quartz_thickness, phase):
    """Mineral label per disc from the band its centre lies in.

    One period is a mica band of ``mica_thickness`` then a quartz band of
    ``quartz_thickness`` [m]; ``phase`` [m] shifts the pattern (drawn once per
    packing so that every angle of one packing uses the same offset).
    """
    if mica_thickness <= 0 or quartz_thickness <= 0:
        raise ValueError("band thicknesses must be positive")
    period = mica_thickness + quartz_thickness
    r = np.mod(band_coordinate(pos, center, angle_deg) + phase, period)
    return np.where(r < mica_thickness, MICA, QUARTZ).astype(np.int8)
