"""How far an added effect's size can move before the fit gets worse, from
re-runs rather than from the diagnosis' linear signature.

The standard error improve reports comes from the diagnosis' secant
signature: exact for a model linear in the size, optimistic where the
response saturates (a platen friction whose ends already lock changes
little more) and pessimistic where it steepens. The profile re-runs the
model with the size moved away from its fitted value, the calibration knobs
and the effect's other parameters re-fitted (one linear step from the fit,
then projected once more), and finds where the weighted misfit has risen by
RISE: the 68 % profile interval (chi-square, one degree of freedom; Venzon
and Moolgavkar 1988, Applied Statistics 37:87-94)."""
import math

import numpy as np

from pipeline.loop.ranking import projector

RISE = 1.0          # rise of the weighted misfit at a 68 % interval's edge
PROBES = 2          # re-runs at most per side: at 2 and 4 standard errors


def profile(fun, x, jac, free, lo, hi, se, probes=PROBES):
    """The profile of parameter 0 about the fitted ``x``: ``fun(x)`` the
    weighted residuals of a re-run, ``jac`` their Jacobian (columns as in x),
    ``free`` which coordinates the fit moves, ``lo``/``hi`` their bounds and
    ``se`` parameter 0's linear standard error. Returns a dict: interval (low,
    high), edges (per side: "rise" where the misfit rose by RISE, "range"
    where the parameter's range ends first, "probed" where the probes ended
    first: the interval is at least that wide), points [(value, rise)]."""
    rest = [j for j in np.flatnonzero(free) if j != 0]
    keep = projector(jac[:, rest])
    r0 = fun(x)

    def misfit(r):
        return float(np.sum((keep @ r) ** 2))

    base = misfit(r0)
    step = 2.0 * se if math.isfinite(se) and se > 0 else 0.25 * (hi[0] - lo[0])
    points, interval, edges = [(float(x[0]), 0.0)], [], []
    for side in (-1.0, 1.0):
        last, edge, how = (float(x[0]), 0.0), None, "probed"
        for k in range(probes):
            value = float(np.clip(x[0] + side * step * 2 ** k, lo[0], hi[0]))
            if value == last[0]:
                how = "range"
                break
            rise = misfit(fun(_moved(x, r0, jac, rest, value, lo, hi))) - base
            if not math.isfinite(rise):
                # a re-run that gave no value: this side ends at the last probe
                break
            points.append((value, rise))
            if rise >= RISE:
                # on a quadratic profile the root of the rise is linear in the value
                a, b = math.sqrt(max(last[1], 0.0)), math.sqrt(rise)
                edge, how = last[0] + (value - last[0]) * (1.0 - a) / (b - a), "rise"
                break
            last = (value, rise)
            if value in (lo[0], hi[0]):
                how = "range"
                break
        interval.append(last[0] if edge is None else edge)
        edges.append(how)
    return dict(interval=tuple(interval), edges=tuple(edges), points=sorted(points))


def _moved(x, r, jac, rest, value, lo, hi):
    """``x`` with parameter 0 at ``value`` and the ``rest`` re-fitted by one
    linear step from the residuals ``r`` at x."""
    out = x.copy()
    out[0] = value
    if rest:
        out[rest] -= np.linalg.pinv(jac[:, rest]) @ (r + jac[:, 0] * (value - x[0]))
    return np.clip(out, lo, hi)
