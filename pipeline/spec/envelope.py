"""The Mohr-Coulomb envelope: the linear fit a rock mechanic makes of peak
stresses against confinement, for the model's tests and the lab's alike."""
import math

import numpy as np


def mohr_coulomb(sigma3, sigma1):
    """Linear Mohr-Coulomb fit sigma1 = a + b sigma3 (least squares).

    Returns (cohesion, friction angle [deg], slope b, intercept a), with
    b = (1 + sin phi) / (1 - sin phi) and a = 2 c cos phi / (1 - sin phi);
    cohesion in the units of the stresses given.
    """
    s3 = np.asarray(sigma3, float)
    s1 = np.asarray(sigma1, float)
    if len(s3) < 2 or np.ptp(s3) == 0:
        raise ValueError("a Mohr-Coulomb fit needs at least two distinct confinements")
    b, a = np.polyfit(s3, s1, 1)
    if b <= 1.0:
        return math.nan, math.nan, float(b), float(a)
    sin_phi = (b - 1.0) / (b + 1.0)
    phi = math.asin(sin_phi)
    c = a * (1.0 - sin_phi) / (2.0 * math.cos(phi))
    return float(c), math.degrees(phi), float(b), float(a)
