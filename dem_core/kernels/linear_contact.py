"""Linear frictional contact (no tension, Coulomb slip) for discs that touch
without a flat joint, and for disc-wall contacts."""
import math

import numpy as np

from dem_core.jit import jit


@jit
def linear_forces(discs, lin, dt):
    """Add the forces of the candidate pairs ``lin`` that currently overlap.

    ``lin.kn``/``lin.ks`` are whole-contact stiffnesses [N/m]; ``lin.fs`` is the
    shear force history on disc j along t = (-n_y, n_x).
    """
    pos, vel, spin, rad = discs.pos, discs.vel, discs.spin, discs.rad
    force, moment = discs.force, discs.moment
    lin_i, lin_j, lin_kn, lin_ks, lin_mu, lin_fs = lin.i, lin.j, lin.kn, lin.ks, lin.mu, lin.fs
    # unsigned indices spare numba's negative-index wraparound on every access
    for c in range(np.uint32(lin_i.shape[0])):
        i = np.uint32(lin_i[c])
        j = np.uint32(lin_j[c])
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        d = math.sqrt(dx * dx + dy * dy)
        gs = d - rad[i] - rad[j]
        if gs >= 0.0:
            lin_fs[c] = 0.0
            continue
        nx = dx / d
        ny = dy / d
        tx = -ny
        ty = nx
        a = rad[i] + 0.5 * gs
        rix = a * nx
        riy = a * ny
        rjx = rix - dx
        rjy = riy - dy
        vrx = (vel[j, 0] - spin[j] * rjy) - (vel[i, 0] - spin[i] * riy)
        vry = (vel[j, 1] + spin[j] * rjx) - (vel[i, 1] + spin[i] * rix)
        dus = (vrx * tx + vry * ty) * dt
        fn = -lin_kn[c] * gs          # compression positive
        fs = lin_fs[c] - lin_ks[c] * dus
        fmax = lin_mu[c] * fn
        if fs > fmax:
            fs = fmax
        elif fs < -fmax:
            fs = -fmax
        lin_fs[c] = fs
        f2x = fn * nx + fs * tx
        f2y = fn * ny + fs * ty
        force[j, 0] += f2x
        force[j, 1] += f2y
        force[i, 0] -= f2x
        force[i, 1] -= f2y
        moment[j] += rjx * f2y - rjy * f2x
        moment[i] += -(rix * f2y - riy * f2x)


@jit
def wall_forces(discs, walls, dt):
    """Rigid walls; ``walls.n`` is the unit normal into the specimen at the
    point ``walls.p``. A wall with ``walls.r[w] == 0`` is an infinite line; one
    with ``walls.r[w] > 0`` is a concave circular jaw of that radius whose apex
    is ``walls.p`` (centre ``walls.p + walls.r walls.n``): the contact normal of
    each disc then points from its contact point to the jaw's centre. A jaw
    acts only on the discs on its apex side of the centre.

    Only the candidate discs ``walls.disc[walls.start[w]:walls.start[w + 1]]``
    (ascending) are checked against wall w; the others are too far to touch it
    (dem_core.simulation keeps the lists valid).
    Each disc-wall pair keeps its own shear history ``walls.fs[w, i]``.
    ``walls.force[w]`` receives the total force the discs exert on wall w.
    """
    pos, vel, spin, rad = discs.pos, discs.vel, discs.spin, discs.rad
    force, moment = discs.force, discs.moment
    wall_p, wall_n, wall_v, wall_r = walls.p, walls.n, walls.v, walls.r
    wall_kn, wall_ks, wall_mu, wall_fs = walls.kn, walls.ks, walls.mu, walls.fs
    wall_start, wall_disc = walls.start, walls.disc
    wall_force, wall_ncontact = walls.force, walls.ncontact
    nw = wall_p.shape[0]
    for w in range(nw):
        wall_force[w, 0] = 0.0
        wall_force[w, 1] = 0.0
        wall_ncontact[w] = 0
        if wall_kn[w] <= 0.0:
            continue
        px = wall_p[w, 0]
        py = wall_p[w, 1]
        radius = wall_r[w]
        cx = px + radius * wall_n[w, 0]
        cy = py + radius * wall_n[w, 1]
        kn = wall_kn[w]
        ks = wall_ks[w]
        mu = wall_mu[w]
        wnx = wall_n[w, 0]
        wny = wall_n[w, 1]
        for q in range(wall_start[w], wall_start[w + 1]):
            i = np.uint32(wall_disc[q])
            nx = wnx
            ny = wny
            if radius > 0.0:
                ux = cx - pos[i, 0]
                uy = cy - pos[i, 1]
                if ux * nx + uy * ny <= 0.0:
                    wall_fs[w, i] = 0.0
                    continue
                d = math.sqrt(ux * ux + uy * uy)
                nx = ux / d
                ny = uy / d
                dist = radius - d
            else:
                dist = (pos[i, 0] - px) * nx + (pos[i, 1] - py) * ny
            gap = dist - rad[i]
            if gap >= 0.0:
                wall_fs[w, i] = 0.0
                continue
            tx = -ny
            ty = nx
            rx = -dist * nx
            ry = -dist * ny
            vrx = vel[i, 0] - spin[i] * ry - wall_v[w, 0]
            vry = vel[i, 1] + spin[i] * rx - wall_v[w, 1]
            fs = wall_fs[w, i] - ks * (vrx * tx + vry * ty) * dt
            fn = -kn * gap
            fmax = mu * fn
            if fs > fmax:
                fs = fmax
            elif fs < -fmax:
                fs = -fmax
            wall_fs[w, i] = fs
            fx = fn * nx + fs * tx
            fy = fn * ny + fs * ty
            force[i, 0] += fx
            force[i, 1] += fy
            moment[i] += rx * fy - ry * fx
            wall_force[w, 0] -= fx
            wall_force[w, 1] -= fy
            wall_ncontact[w] += 1
