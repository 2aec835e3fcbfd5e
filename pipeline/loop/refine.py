"""A search of an effect's parameters by re-runs, where the linearised fit
leaves structure.

improve's least-squares fit takes the diagnosis' secant signatures as its
Jacobian throughout. Where an effect's response changes shape with its size
(a soft foliation shear deepens the modulus dip at 30-45 deg much faster
than it lowers the modulus across the layers), no fixed Jacobian points to
the best fit, and the fit stops where the secant says it is done. The search
here trusts only re-runs for the effect's parameters: each trial runs the
model with the calibration knobs where the fit left them, and scores the
weighted misfit left once the knobs are re-fitted linearly to it (their
signatures are small steps, so that part of the linearisation holds). The
derivative-free optimiser builds quadratic models of the misfit from the
trials (COBYQA: Ragonneau and Zhang 2023, scipy.optimize.minimize); the
coordinates are scaled to their ranges so that one trust-region radius fits
them all. The point it ends at, with the knobs re-fitted, is run once more:
that run, not the model of it, is the fit.
"""
import numpy as np
from scipy import optimize

from pipeline.loop.ranking import projector

EVALS = 8            # re-runs the search may take
RADIUS = 0.15        # first trust-region radius, as a share of each range


def search(fun, x, knob_jac, q, lo, hi, evals=EVALS):
    """The point to run after searching the effect's coordinates x[:q] from
    ``x``, the knobs x[q:] (columns ``knob_jac`` of the weighted Jacobian)
    held in the runs and re-fitted linearly to each: ``fun(x)`` the weighted
    residuals of a run (NaN where it gave no value: such a trial scores
    inf). Returns x with the best coordinates found and the knobs re-fitted
    to their run (left as they were where it gave no value)."""
    keep = projector(knob_jac)
    span = hi[:q] - lo[:q]

    def point(u):
        out = x.copy()
        out[:q] = np.clip(lo[:q] + u * span, lo[:q], hi[:q])
        return out

    def misfit(u):
        r = fun(point(u))
        return float(np.sum((keep @ r) ** 2)) if np.isfinite(r).all() else np.inf

    start = (x[:q] - lo[:q]) / span
    # COBYQA returns the best point it evaluated, the start among them
    found = optimize.minimize(misfit, start, method="COBYQA", bounds=[(0.0, 1.0)] * q,
                              options=dict(maxfev=evals, initial_tr_radius=RADIUS))
    out = point(found.x)
    r = fun(out)
    if np.isfinite(r).all():
        out[q:] = np.clip(out[q:] - np.linalg.pinv(knob_jac) @ r, lo[q:], hi[q:])
    return out
