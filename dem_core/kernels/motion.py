"""Leapfrog (velocity-Verlet with half-step velocities) and local damping."""
import math

import numpy as np

from dem_core.jit import jit, jit_inline


@jit_inline
def _damped(f, v, a, damping, dt):
    # Cundall's non-viscous damping, sign taken on the mid-step velocity (Yade form)
    # The sign of the power is random from disc to disc, so a branch on it is
    # mispredicted half the time: select the factor arithmetically instead.
    # 1 - d * (+1, -1, 0) is exactly 1 - d, 1 + d, 1.
    return a * (1.0 - damping * np.sign(f * (v + 0.5 * dt * a)))


@jit
def leapfrog(discs, damping, dt):
    """Advance every disc one step; return the largest squared displacement
    since ``discs.ref_pos`` (the last neighbour-list build) and the largest
    squared step length (for the stability check)."""
    pos, vel, rot, spin = discs.pos, discs.vel, discs.rot, discs.spin
    force, moment, mass, inertia = discs.force, discs.moment, discs.mass, discs.inertia
    ref_pos = discs.ref_pos
    max_d2 = 0.0
    max_step2 = 0.0
    # an unsigned index spares numba's negative-index wraparound on every access
    for i in range(np.uint32(pos.shape[0])):
        inv_m = 1.0 / mass[i]
        for k in range(2):
            f = force[i, k]
            a = f * inv_m
            if damping > 0.0:
                a = _damped(f, vel[i, k], a, damping, dt)
            vel[i, k] += a * dt
            pos[i, k] += vel[i, k] * dt
        aw = moment[i] / inertia[i]
        if damping > 0.0:
            aw = _damped(moment[i], spin[i], aw, damping, dt)
        spin[i] += aw * dt
        rot[i] += spin[i] * dt
        ddx = pos[i, 0] - ref_pos[i, 0]
        ddy = pos[i, 1] - ref_pos[i, 1]
        d2 = ddx * ddx + ddy * ddy
        if d2 > max_d2:
            max_d2 = d2
        s2 = (vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1]) * dt * dt
        if s2 > max_step2 or math.isnan(s2):
            max_step2 = s2 if not math.isnan(s2) else math.inf
    return max_d2, max_step2
