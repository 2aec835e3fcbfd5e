"""Stable timestep from masses and contact stiffnesses (reference section 5.3)."""
import numpy as np

SAFETY_FACTOR = 0.8


def critical_timestep(mass, inertia, rad, pairs_stiff, extra_translational=None,
                      safety=SAFETY_FACTOR):
    """Per-body bound min(sqrt(m / sum(Kn + Ks)), sqrt(I / sum(Ks R^2 + Ktheta))),
    minimised over bodies and scaled by ``safety``.

    ``pairs_stiff`` is a list of (i, j, Kn, Ks, Ktheta) arrays, one entry per
    contact set; ``extra_translational`` adds stiffness (walls) per body.
    The per-body sum is itself conservative by about sqrt(2) against the
    Gershgorin bound, so a few contacts formed later stay stable.
    """
    n = mass.shape[0]
    kt = np.zeros(n)
    kr = np.zeros(n)
    for i, j, kn, ks, kth in pairs_stiff:
        for idx in (i, j):
            np.add.at(kt, idx, kn + ks)
            np.add.at(kr, idx, ks * rad[idx] ** 2 + kth)
    if extra_translational is not None:
        kt += extra_translational
        kr += extra_translational * rad ** 2
    with np.errstate(divide="ignore"):
        dt_t = np.sqrt(np.where(kt > 0, mass / kt, np.inf))
        dt_r = np.sqrt(np.where(kr > 0, inertia / kr, np.inf))
    dt = safety * float(min(dt_t.min(initial=np.inf), dt_r.min(initial=np.inf)))
    if not np.isfinite(dt):
        raise ValueError("no contacts: the timestep is undefined")
    return dt
