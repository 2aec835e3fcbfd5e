"""Rock-mechanics properties from virtual-test histories (ISRM conventions).

Inputs and outputs here are SI (Pa) unless a name says otherwise; stresses and
strains are compression-positive.
"""
import math

import numpy as np

from dem_core.lab.loading import GAUGE_KEYS

E50_WINDOW = (0.4, 0.6)     # share of peak for the tangent modulus at 50 %
# crack initiation: the first record by which this share of the cracks at the
# peak has formed (the onset of the crack count, as Eberhardt et al. 1998 read
# it from acoustic emission; one or two early breaks of a random packing are
# not yet the onset)
CI_SHARE = 0.01
GAUGE_AXIAL, GAUGE_LATERAL = GAUGE_KEYS


def peak(history):
    k = int(np.argmax(history["axial_stress"]))
    return k, float(history["axial_stress"][k])


def _window(history, stress_offset, lo=E50_WINDOW[0], hi=E50_WINDOW[1]):
    """Pre-peak records whose deviator (stress above ``stress_offset``) lies in
    [lo, hi] x its peak."""
    s = np.asarray(history["axial_stress"]) - stress_offset
    k = int(np.argmax(s))
    return np.flatnonzero((s[:k + 1] >= lo * s[k]) & (s[:k + 1] <= hi * s[k]))


def _slope(history, stress_offset, key, strain):
    """d(key)/d(strain) over the window; nan with fewer than 3 records."""
    sel = _window(history, stress_offset)
    if len(sel) < 3:
        return math.nan
    # a constant offset does not change a slope, so the total stress serves for E
    return float(np.polyfit(np.asarray(history[strain])[sel],
                            np.asarray(history[key])[sel], 1)[0])


def tangent_modulus(history, stress_offset=0.0, strain=GAUGE_AXIAL):
    """E_t50: slope of a straight-line fit of axial stress on the axial strain
    history named ``strain`` (the central gauge's by default; "axial_strain"
    for the platens') over 40-60 % of the peak (deviator above
    ``stress_offset``) on the pre-peak branch [Pa]; nan when fewer than 3
    records fall in the window."""
    return _slope(history, stress_offset, "axial_stress", strain)


def poisson_ratio(history, stress_offset=0.0, lateral=GAUGE_LATERAL, axial=GAUGE_AXIAL):
    """nu = -d(lateral strain) / d(axial strain) over the same window, both
    from the central gauge unless other histories are named."""
    return -_slope(history, stress_offset, lateral, axial)


def crack_initiation_stress(history):
    """sigma_ci [Pa]: axial stress at the first record by which the cracks
    since loading began reach CI_SHARE of those at the peak; nan without
    cracks before the peak."""
    k, _ = peak(history)
    cracks = np.asarray(history["cracks"])
    grown = cracks[:k + 1] - cracks[0]
    if grown[-1] <= 0:
        return math.nan
    first = int(np.argmax(grown >= max(1.0, CI_SHARE * grown[-1])))
    return float(history["axial_stress"][first])


def crack_damage_stress(history):
    """sigma_cd [Pa]: axial stress where the gauge's volumetric (area) strain,
    eps_axial + eps_lateral (compression positive), reverses: its largest
    value before the peak (Martin and Chandler 1994)."""
    k, _ = peak(history)
    volumetric = (np.asarray(history[GAUGE_AXIAL][:k + 1])
                  + np.asarray(history[GAUGE_LATERAL][:k + 1]))
    return float(history["axial_stress"][int(np.argmax(volumetric))])


def brazilian_strength(peak_force_per_m, diameter):
    """sigma_t = 2 F / (pi D t) with t = 1 m [Pa]."""
    return 2.0 * peak_force_per_m / (math.pi * diameter)


def crack_counts(cracks):
    """Counts by mode (tension / shear) and contact family."""
    mode, fam = cracks["mode"], cracks["family"]
    names = ("mica_mica", "quartz_quartz", "mica_quartz")
    out = {"total": int(len(mode)), "tension": int(np.sum(mode == 1)),
           "shear": int(np.sum(mode == 2))}
    for f, name in enumerate(names):
        out[f"tension_{name}"] = int(np.sum((mode == 1) & (fam == f)))
        out[f"shear_{name}"] = int(np.sum((mode == 2) & (fam == f)))
    return out
