"""Flat-joint contact law in 2D (Potyondy 2012, ARMA 12-501).

Bond stresses are tension-positive. The interface of half-width ``rbar`` is split
into ``nr`` equal elements; the normal force and bending moment of each element are
integrated in closed form from the linear gap field g(s) = g_c - theta_b * s, and
strength is checked at the element centroids.

An element whose bonds carry a fracture energy ``gf`` [J/m2] larger than the
elastic energy they store at their strength, sigma_b^2 / (2 k_n), does not break
at sigma_b: it softens linearly to zero stress at the opening w_f = 2 gf / sigma_b,
unloads along the secant to the origin, and its cohesion falls with its tensile
capacity. The energy a bond dissipates per unit area is then gf whatever the
particle size; a brittle bond's, sigma_b^2 / (2 k_n), grows with the radius (k_n
falls as 1 / R), and with it the fracture toughness of the assembly.

A contact of kind SMOOTH is a smooth joint (Mas Ivars et al. 2011): the same
elements and strengths, but its normal is the fixed joint-plane normal instead
of the line of centres, its opening is the centres' separation along that
normal, and it has no bending: the discs slide past each other along the plane.
"""
import math

import numpy as np

from dem_core.jit import jit, jit_inline

# element states; the codes below BONDED carry no bond
UNBONDED = 0        # slit at genesis
BROKEN_TENSION = 1
BROKEN_SHEAR = 2
BONDED = 3
SOFTENING = 4       # bonded, past its tensile strength, on the softening branch

FLAT = 0            # contact kinds
SMOOTH = 1


@jit_inline
def softening_branch(gmax, wf, sigb, kn):
    """Share of the tensile strength an element has left after its largest opening
    ``gmax`` on the linear softening branch that ends at ``wf``, and the secant
    normal stiffness back to the origin. Branch-free, so that the numpy energy
    diagnostic calls its ``py_func`` on arrays."""
    left = (wf - gmax) / (wf - sigb / kn)
    return left, left * sigb / gmax


@jit_inline
def unbonded_element(g_e, theta_b, le, kn):
    """Compression-only resultant (F tension-positive, M about the centroid).

    Only the part of the element where the surfaces overlap carries stress; the
    gap varies linearly, so that part is a triangle or the whole element.
    """
    g1 = g_e + 0.5 * theta_b * le   # gap at u = -le/2
    g2 = g_e - 0.5 * theta_b * le   # gap at u = +le/2
    if g1 <= 0.0 and g2 <= 0.0:
        return kn * le * g_e, -kn * le * le * le / 12.0 * theta_b
    if g1 >= 0.0 and g2 >= 0.0:
        return 0.0, 0.0
    if g1 < 0.0:
        ell = le * g1 / (g1 - g2)
        f = 0.5 * kn * g1 * ell
        return f, f * (-0.5 * le + ell / 3.0)
    ell = le * g2 / (g2 - g1)
    f = 0.5 * kn * g2 * ell
    return f, f * (0.5 * le - ell / 3.0)


@jit
def flat_joint_forces(discs, bonds, cracks, delete_gap_ratio, dt, step, time):
    """Add every active flat joint's force and moment to both discs.

    Breaks elements (tension first, then Coulomb shear), logs each break in the
    crack buffers, and deactivates fully broken interfaces that have opened by
    more than ``delete_gap_ratio * rbar``. Returns the number of interfaces
    deactivated this call (the caller then rebuilds the neighbour list).
    """
    pos, vel, rot, spin, rad = discs.pos, discs.vel, discs.rot, discs.spin, discs.rad
    force, moment = discs.force, discs.moment
    fj_i, fj_j, fj_g0, fj_th0, fj_rbar = bonds.i, bonds.j, bonds.g0, bonds.th0, bonds.rbar
    fj_kn, fj_ks, fj_sigb, fj_cb, fj_tanphi = bonds.kn, bonds.ks, bonds.sigb, bonds.cb, bonds.tanphi
    fj_mu, fj_family, fj_state, fj_fs = bonds.mu, bonds.family, bonds.state, bonds.fs
    fj_active, fj_kind, fj_jn = bonds.active, bonds.kind, bonds.jn
    fj_gf, fj_dmg = bonds.gf, bonds.dmg
    crack_f, crack_i, n_cracks = cracks.f, cracks.i, cracks.n
    nr = fj_state.shape[1]
    cap = crack_f.shape[0]
    n_deleted = 0
    # unsigned indices spare numba's negative-index wraparound on every access
    for c in range(np.uint32(fj_i.shape[0])):
        if fj_active[c] == 0:
            continue
        i = np.uint32(fj_i[c])
        j = np.uint32(fj_j[c])
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        d = math.sqrt(dx * dx + dy * dy)
        gs = d - rad[i] - rad[j]
        smooth = fj_kind[c] == SMOOTH
        if smooth:
            nx = fj_jn[c, 0]
            ny = fj_jn[c, 1]
            a = 0.5 * d
        else:
            nx = dx / d
            ny = dy / d
            a = rad[i] + 0.5 * gs
        tx = -ny
        ty = nx
        xcx = pos[i, 0] + a * nx
        xcy = pos[i, 1] + a * ny
        # contact-point velocity of each disc: v + omega z x (xc - x)
        rjx = xcx - pos[j, 0]
        rjy = xcy - pos[j, 1]
        rix = xcx - pos[i, 0]
        riy = xcy - pos[i, 1]
        if smooth:
            # a smooth joint moves with the centres and exerts no moment: with a
            # lever arm its normal force would turn the discs without the turn
            # feeding back (a non-symmetric stiffness, which flutters)
            rjx = 0.0
            rjy = 0.0
            rix = 0.0
            riy = 0.0
        vrx = (vel[j, 0] - spin[j] * rjy) - (vel[i, 0] - spin[i] * riy)
        vry = (vel[j, 1] + spin[j] * rjx) - (vel[i, 1] + spin[i] * rix)
        dus = (vrx * tx + vry * ty) * dt

        rbar = fj_rbar[c]
        le = 2.0 * rbar / nr
        kn = fj_kn[c]
        ks_ae = fj_ks[c] * le
        if smooth:
            # g0 holds the centres' separation along the joint normal at installation
            gc = dx * nx + dy * ny - fj_g0[c]
            thb = 0.0
        else:
            gc = gs - fj_g0[c]
            thb = (rot[j] - rot[i]) - fj_th0[c]
        intact = True
        for e in range(nr):
            if fj_state[c, e] != BONDED:
                intact = False
                break
        if intact:
            # Fast path for a wholly bonded interface: every element carries the
            # same shear force, and the element with the largest opening is the
            # first to fail in tension and in shear, so checking it decides all.
            fs = fj_fs[c, 0] - ks_ae * dus
            sig = kn * (gc + abs(thb) * (rbar - 0.5 * le))
            if sig <= fj_sigb[c] and abs(fs) / le <= fj_cb[c] - sig * fj_tanphi[c]:
                for e in range(nr):
                    fj_fs[c, e] = fs
                fn = kn * 2.0 * rbar * gc
                fsum = nr * fs
                mc = -kn * thb * 8.0 * rbar * rbar * rbar / 12.0
                n_bonded = nr
            else:
                intact = False
        if not intact:
            fn = 0.0
            fsum = 0.0
            mc = 0.0
            n_bonded = 0
            for e in range(nr):
                se = -rbar + (e + 0.5) * le
                ge = gc - thb * se
                fs = fj_fs[c, e] - ks_ae * dus
                st = fj_state[c, e]
                if st == BONDED or st == SOFTENING:
                    sigb = fj_sigb[c]
                    mode = 0
                    if st == BONDED and kn * ge > sigb:
                        if 2.0 * fj_gf[c] * kn > sigb * sigb:
                            st = SOFTENING
                            fj_state[c, e] = SOFTENING
                        else:
                            mode = BROKEN_TENSION
                    # tension-side stiffness and the share of strength left
                    ke = kn
                    left = 1.0
                    if st == SOFTENING:
                        gmax = max(fj_dmg[c, e], ge)
                        fj_dmg[c, e] = gmax
                        wf = 2.0 * fj_gf[c] / sigb
                        if gmax >= wf:
                            mode = BROKEN_TENSION
                        else:
                            left, secant = softening_branch(gmax, wf, sigb, kn)
                            if ge > 0.0:
                                ke = secant
                    fe = ke * le * ge
                    me = -ke * le * le * le / 12.0 * thb
                    sig = ke * ge
                    if mode == 0 and abs(fs) / le > left * fj_cb[c] - sig * fj_tanphi[c]:
                        mode = BROKEN_SHEAR
                    if mode != 0:
                        st = mode
                        fj_state[c, e] = mode
                        k = n_cracks[0]
                        if k < cap:
                            crack_f[k, 0] = time
                            crack_f[k, 1] = xcx + se * tx
                            crack_f[k, 2] = xcy + se * ty
                            crack_f[k, 3] = math.atan2(ty, tx)
                            crack_i[k, 0] = step
                            crack_i[k, 1] = c
                            crack_i[k, 2] = e
                            crack_i[k, 3] = mode
                            crack_i[k, 4] = fj_family[c]
                        n_cracks[0] = k + 1
                    else:
                        n_bonded += 1
                if st < BONDED:             # a slit or broken element
                    fe, me = unbonded_element(ge, thb, le, kn)
                    fmax = -fj_mu[c] * fe
                    if fe >= 0.0:
                        fs = 0.0
                    elif fs > fmax:
                        fs = fmax
                    elif fs < -fmax:
                        fs = -fmax
                fj_fs[c, e] = fs
                fn += fe
                fsum += fs
                mc += fe * se + me
        # a broken smooth joint ends once the discs no longer touch (they may
        # have slid apart along the plane without opening it)
        opening = gs if smooth else gc - abs(thb) * rbar
        if n_bonded == 0 and opening > delete_gap_ratio * rbar:
            fj_active[c] = 0
            for e in range(nr):
                fj_fs[c, e] = 0.0
            n_deleted += 1
            continue
        # force on disc j: tension (fn > 0) pulls it back along -n
        f2x = -fn * nx + fsum * tx
        f2y = -fn * ny + fsum * ty
        force[j, 0] += f2x
        force[j, 1] += f2y
        force[i, 0] -= f2x
        force[i, 1] -= f2y
        if smooth:
            continue
        moment[j] += rjx * f2y - rjy * f2x + mc
        moment[i] += -(rix * f2y - riy * f2x) - mc
    return n_deleted
