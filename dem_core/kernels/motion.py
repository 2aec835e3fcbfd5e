"""Leapfrog (velocity-Verlet with half-step velocities) and local damping."""
import math

from dem_core.jit import jit, jit_inline


@jit_inline
def _damped(f, v, a, damping, dt):
    # Cundall's non-viscous damping, sign taken on the mid-step velocity (Yade form)
    vm = v + 0.5 * dt * a
    p = f * vm
    if p > 0.0:
        return a * (1.0 - damping)
    if p < 0.0:
        return a * (1.0 + damping)
    return a


@jit
def leapfrog(pos, vel, rot, spin, force, moment, mass, inertia, damping, dt,
             ref_pos):
    """Advance every disc one step; return the largest squared displacement
    since ``ref_pos`` (the last neighbour-list build) and the largest squared
    step length (for the stability check)."""
    max_d2 = 0.0
    max_step2 = 0.0
    for i in range(pos.shape[0]):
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
