"""The persistent flat-joint contact table and its installation."""
from dataclasses import dataclass

import numpy as np

from dem_core.kernels.flat_joint import BONDED, UNBONDED
from dem_core.kernels.groups import Bonds
from dem_core.kernels.neighbors import contact_family, find_pairs, pair_stiffnesses
from dem_core.material import family_arrays


@dataclass
class FlatJoints:
    """Struct-of-arrays of flat-joint contacts, sorted by (i, j), i < j.

    ``g0`` is the surface gap at installation (the interface is made flush there,
    so installation is stress-free) and ``th0`` the relative rotation then.
    ``kn``/``ks`` are per unit area [Pa/m]; strengths [Pa]; ``gf`` the bonds'
    fracture energy [J/m2]; ``state`` holds one code per element (3 bonded,
    4 bonded and softening, 0 slit, 1 broken in tension, 2 broken in shear) and
    ``dmg`` a softening element's largest opening [m].
    ``kind`` is 0 for a flat joint, 1 for a smooth joint whose unit plane
    normal ``jn`` points from disc i to disc j (then ``g0`` is the centres'
    separation along ``jn`` at installation).
    """
    i: np.ndarray
    j: np.ndarray
    g0: np.ndarray
    th0: np.ndarray
    rbar: np.ndarray
    kn: np.ndarray
    ks: np.ndarray
    sigb: np.ndarray
    cb: np.ndarray
    tanphi: np.ndarray
    mu: np.ndarray
    family: np.ndarray
    state: np.ndarray
    fs: np.ndarray
    active: np.ndarray
    kind: np.ndarray
    jn: np.ndarray
    gf: np.ndarray
    dmg: np.ndarray

    @classmethod
    def empty(cls, n_elements=4):
        z = np.zeros(0)
        zi = np.zeros(0, np.int32)
        return cls(zi, zi.copy(), z, z.copy(), z.copy(), z.copy(), z.copy(), z.copy(),
                   z.copy(), z.copy(), z.copy(), np.zeros(0, np.int8),
                   np.zeros((0, n_elements), np.int8), np.zeros((0, n_elements)),
                   np.zeros(0, np.uint8), np.zeros(0, np.int8), np.zeros((0, 2)),
                   z.copy(), np.zeros((0, n_elements)))

    def __len__(self):
        return self.i.shape[0]

    def arrays(self):
        """The kernels' view (shared arrays, no copies)."""
        return Bonds(**{k: getattr(self, k) for k in Bonds._fields})


def installation_pairs(pos, rad, gap):
    """Pairs with surface gap <= ``gap`` and their gaps (the flush reference)."""
    pi, pj = find_pairs(pos, rad, gap + 1e-15)
    d = np.hypot(*(pos[pj] - pos[pi]).T)
    gs = d - rad[pi] - rad[pj]
    keep = gs <= gap
    return pi[keep], pj[keep], gs[keep]


def build_flat_joints(pos, rad, rot, label, pairs, gaps, draws, material):
    """Flat joints for every installation pair, with the pair family's
    microparameters and bonded state drawn from the packing's fixed random
    numbers ``draws`` (shape (n_pairs, 1 + n_elements), uniform in [0, 1))."""
    pi, pj = pairs
    nr = material.n_elements
    fam = np.array([contact_family(a, b) for a, b in zip(label[pi], label[pj])],
                   np.int8) if len(pi) else np.zeros(0, np.int8)
    arr = family_arrays(material)
    kn, ks = pair_stiffnesses(rad, label, pi, pj, fam, arr["emod"], arr["kratio"],
                              arr["interface_cn"], arr["interface_cs"])
    bf = arr["bonded_fraction"][fam]
    if material.bonded_fraction_mode == "contact":
        bonded = np.repeat((draws[:, 0] < bf)[:, None], nr, axis=1)
    else:
        bonded = draws[:, 1:1 + nr] < bf[:, None]
    state = np.where(bonded, BONDED, UNBONDED).astype(np.int8)
    tanphi = np.tan(np.radians(arr["friction_angle_deg"]))[fam]
    return FlatJoints(
        i=pi.astype(np.int32), j=pj.astype(np.int32), g0=gaps.astype(float),
        th0=(rot[pj] - rot[pi]).astype(float),
        rbar=material.radius_multiplier * np.minimum(rad[pi], rad[pj]),
        kn=kn, ks=ks, sigb=arr["tensile_strength"][fam],
        cb=arr["cohesion"][fam], tanphi=tanphi, mu=arr["friction"][fam],
        family=fam, state=state, fs=np.zeros((len(pi), nr)),
        active=np.ones(len(pi), np.uint8), kind=np.zeros(len(pi), np.int8),
        jn=np.zeros((len(pi), 2)), gf=arr["fracture_energy"][fam],
        dmg=np.zeros((len(pi), nr)))


def interface_stiffness(fj):
    """Whole-interface axial, shear and bending stiffness [N/m, N/m, N m/rad]."""
    width = 2.0 * fj.rbar
    return fj.kn * width, fj.ks * width, fj.kn * width ** 3 / 12.0


def bond_draws(rng, n_pairs, n_elements_max=16):
    """Fixed uniform numbers per installation pair, so the bonded set does not
    depend on the layering angle or on how many elements are used."""
    return rng.random((n_pairs, 1 + n_elements_max))
