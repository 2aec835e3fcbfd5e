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
and Moolgavkar 1988, Applied Statistics 37:87-94).

A re-run is a new draw as well as a new size: a bonded-particle specimen
fails along a path that a small change of any parameter can move, so two
runs of the same packings differ even where the size has stopped acting.
Given each run's per-packing values, the profile measures that scatter from
the paired differences between a probe and the fit and calls an edge only
where the rise exceeds RISE and twice the standard deviation the scatter
gives it; a plateau the re-runs only jitter on is not mistaken for a bound.
(The scatter adds nothing to the rise on average: the fit's own run carries
as much of it as the probe's.)

The re-fit of the knobs at a probe is linear, and the misfit it leaves is
what the fit projects, not what a run gives: where the knobs act far from
linearly, a probe can sit inside the interval on the projection while its
own run, the knobs one linear step from the fit, is far worse. Such a probe
has the knobs (and the effect's other parameters) fitted by re-runs and is
scored on that run's own misfit, unprojected. A fit that stops short leaves
it above what the best knobs would (an edge nearer the fit than the true
one); the least of several runs, each a new draw, lies below where runs
scatter (an edge farther out)."""
import math

import numpy as np

from pipeline.loop.ranking import projector

RISE = 1.0          # rise of the weighted misfit at a 68 % interval's edge
# re-runs at most per side, at 2, 4 and 8 standard errors: where re-runs scatter
# (24 points, three packings) the 2 s.e. probe alone cannot show its rise of 4
PROBES = 3
SIGNIFICANT = 2.0   # a rise counts beyond this many standard deviations of its scatter


def profile(fun, x, jac, free, lo, hi, se, refit, probes=PROBES, draws=None):
    """The profile of parameter 0 about the fitted ``x``: ``fun(x)`` the
    weighted residuals of a re-run, ``jac`` their Jacobian (columns as in x),
    ``free`` which coordinates the fit moves, ``lo``/``hi`` their bounds and
    ``se`` parameter 0's linear standard error; ``draws(x)``, when given, the
    re-run's per-packing model values over sigma, (n, packings), NaN where a
    packing failed (without it re-runs are taken as exact). Returns a dict:
    interval (low, high), edges (per side: "rise" where the misfit rose by
    RISE beyond the re-runs' scatter, "range" where the parameter's range
    ends first, "probed" where the probes ended first, "scatter" where they
    ended with a rise the re-runs' scatter could make: the interval is at
    least that wide), points [(value, rise)], scatter [(value, the
    standard deviation the re-runs' scatter gives the rise)] and refitted
    (the values of the probes scored on a re-fit). ``refit(x)`` returns x
    with the other free coordinates fitted by re-runs, parameter 0 held: it
    is called on a probe whose run, unprojected, rose beyond RISE and its
    scatter while its projection did not."""
    rest = [j for j in np.flatnonzero(free) if j != 0]
    keep = projector(jac[:, rest])
    r0 = fun(x)
    d0 = None if draws is None else draws(x)

    def misfit(r):
        return float(np.sum((keep @ r) ** 2))

    base, base_run = misfit(r0), float(r0 @ r0)

    def scored(moved):
        # (rise, its scatter, rise as run, its scatter) of the run at ``moved``
        r = fun(moved)
        diff = None if d0 is None else draws(moved) - d0
        if diff is None:
            return misfit(r) - base, 0.0, float(r @ r) - base_run, 0.0
        return (misfit(r) - base, rerun_scatter(keep, r, diff), float(r @ r) - base_run,
                rerun_scatter(np.eye(len(r)), r, diff))

    step = 2.0 * se if math.isfinite(se) and se > 0 else 0.25 * (hi[0] - lo[0])
    points, scatter, interval, edges, refitted = [(float(x[0]), 0.0)], [], [], [], []
    for side in (-1.0, 1.0):
        last, edge, how = (float(x[0]), 0.0), None, "probed"
        for k in range(probes):
            value = float(np.clip(x[0] + side * step * 2 ** k, lo[0], hi[0]))
            if value == last[0]:
                how = "range"
                break
            moved = _moved(x, r0, jac, rest, value, lo, hi)
            rise, spread, as_run, spread_run = scored(moved)
            if (rise < max(RISE, SIGNIFICANT * spread)
                    and as_run >= max(RISE, SIGNIFICANT * spread_run)):
                # the projection uses the knobs' action at the fit, which here is
                # belied: the run with the knobs fitted by re-runs is the measure
                _, _, rise, spread = scored(refit(moved))
                refitted.append(value)
            if not math.isfinite(rise):
                # a re-run that gave no value: this side ends at the last probe
                break
            points.append((value, rise))
            scatter.append((value, spread))
            if rise >= max(RISE, SIGNIFICANT * spread):
                # on a quadratic profile the root of the rise is linear in the value;
                # a scattered probe below the edge says less than the fit itself
                start = last if spread == 0.0 else (float(x[0]), 0.0)
                a, b = math.sqrt(max(start[1], 0.0)), math.sqrt(rise)
                edge, how = start[0] + (value - start[0]) * (1.0 - a) / (b - a), "rise"
                break
            how = "scatter" if rise >= RISE else "probed"
            last = (value, rise)
            if value in (lo[0], hi[0]):
                how = "range"
                break
        interval.append(last[0] if edge is None else edge)
        edges.append(how)
    return dict(interval=tuple(interval), edges=tuple(edges), points=sorted(points),
                scatter=sorted(scatter), refitted=sorted(refitted))


def rerun_scatter(keep, r, diff):
    """The standard deviation that the re-run scatter gives the rise of the
    projected misfit to the probe's residuals ``r`` from the fit's: ``diff``
    the per-packing differences (n, packings) between the probe's run and the
    fit's, over sigma. Each point's mean difference d_i scatters with
    variance tau_i^2 = var(diff_i) / packings; the rise scatters, to first
    order, as 2 (P r).d, and with the second order its variance is about
    4 sum (P r)_i^2 tau_i^2 + 2 sum (P_ii tau_i^2)^2 for independent points.
    Points with fewer than two finished packings add nothing (their scatter
    is unknown)."""
    n = np.sum(np.isfinite(diff), axis=1)
    tau2 = np.zeros(len(diff))
    ok = n >= 2
    tau2[ok] = np.nanvar(diff[ok], axis=1, ddof=1) / n[ok]
    pr = keep @ np.nan_to_num(r)
    return float(math.sqrt(4.0 * np.sum(pr ** 2 * tau2)
                           + 2.0 * np.sum((np.diag(keep) * tau2) ** 2)))


def _moved(x, r, jac, rest, value, lo, hi):
    """``x`` with parameter 0 at ``value`` and the ``rest`` re-fitted by one
    linear step from the residuals ``r`` at x."""
    out = x.copy()
    out[0] = value
    if rest:
        out[rest] -= np.linalg.pinv(jac[:, rest]) @ (r + jac[:, 0] * (value - x[0]))
    return np.clip(out, lo, hi)
