"""Stable timestep from masses and contact stiffnesses: a per-body Gershgorin
bound of the stiffness matrix (docs/modelling.md, Time integration)."""
import numpy as np

SAFETY_FACTOR = 1.0


def critical_timestep(mass, inertia, rad, pairs_stiff, extra_translational=None,
                      safety=SAFETY_FACTOR):
    """``safety`` x sqrt(2) x the per-body bound
    min(sqrt(m / sum(Kn + Ks)), sqrt(I / sum(Ks R^2 + Ktheta))), minimised over bodies.

    ``pairs_stiff`` is a list of (i, j, Kn, Ks, Ktheta) arrays, one entry per
    contact set; ``extra_translational`` adds stiffness (walls) per body.
    The sqrt(2): by Gershgorin the largest eigenfrequency satisfies
    omega^2 <= 2 sum(K) / m, so leapfrog (stable for dt < 2 / omega) is stable
    below sqrt(2) x the per-body bound. Reference 5.3 applies 0.8 to the
    per-body bound alone; measured on bonded clusters that is 0.39-0.43 of the
    true limit, while this choice is 0.69-0.76 of it (tests/physics). A step a
    quarter longer than 0.8 x sqrt(2) left the quick UCS peak unchanged
    (+0.4 +- 1.9 % over 12 tests, the scatter of chaotic crack paths) and cut
    every test's steps by a fifth.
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
    dt = safety * np.sqrt(2.0) * float(min(dt_t.min(initial=np.inf), dt_r.min(initial=np.inf)))
    if not np.isfinite(dt):
        raise ValueError("no contacts: the timestep is undefined")
    return dt
