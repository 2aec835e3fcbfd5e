"""Kinetic and elastic energy, for conservation checks and diagnostics."""
import numpy as np

from dem_core.kernels.flat_joint import BONDED, SOFTENING, softening_branch


def kinetic_energy(mass, inertia, vel, spin):
    """Translational plus rotational kinetic energy [J per m thickness]."""
    return 0.5 * float(np.sum(mass[:, None] * vel ** 2) + np.sum(inertia * spin ** 2))


def bonded_strain_energy(pos, rot, rad, fj):
    """Elastic energy stored in the bonded elements of the flat joints [J/m]:
    normal 1/2 kn (Le ge^2 + Le^3/12 theta_b^2) plus shear fs^2 / (2 ks Le); a
    softening element's normal part with its secant stiffness where it opens."""
    nr = fj.state.shape[1]
    d = np.hypot(*(pos[fj.j] - pos[fj.i]).T)
    gc = d - rad[fj.i] - rad[fj.j] - fj.g0
    thb = rot[fj.j] - rot[fj.i] - fj.th0
    le = 2.0 * fj.rbar / nr
    se = -fj.rbar[:, None] + (np.arange(nr) + 0.5)[None, :] * le[:, None]
    ge = gc[:, None] - thb[:, None] * se
    active = fj.active[:, None] != 0
    softening = (fj.state == SOFTENING) & active
    bonded = ((fj.state == BONDED) & active) | softening
    kn = np.broadcast_to(fj.kn[:, None], ge.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        _, secant = softening_branch.py_func(fj.dmg, (2.0 * fj.gf / fj.sigb)[:, None],
                                             fj.sigb[:, None], fj.kn[:, None])
    ke = np.where(softening & (ge > 0.0), secant, kn)
    normal = 0.5 * ke * (le[:, None] * ge ** 2 + (le ** 3 / 12.0 * thb ** 2)[:, None])
    shear = fj.fs ** 2 / (2.0 * (fj.ks * le)[:, None])
    return float(np.sum(np.where(bonded, normal + shear, 0.0)))
