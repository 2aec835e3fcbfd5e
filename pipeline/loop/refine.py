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
signatures are small steps, taken as elasticities: Knobs). The
derivative-free optimiser builds quadratic models of the misfit from the
trials (COBYQA: Ragonneau and Zhang 2023, scipy.optimize.minimize); the
coordinates are scaled to their ranges so that one trust-region radius fits
them all. The point it ends at, with the knobs re-fitted, is run once more:
that run, not the model of it, is the fit. A value that is not a power of
the knobs (a peak stress of the friction knobs) leaves that one step off the
knobs' fit, so the knobs are then fitted by re-runs with the effect held
(polish), each step kept only where its run lowers the misfit.
"""
import numpy as np
from scipy import optimize

from pipeline.loop.ranking import projector

EVALS = 8            # re-runs the search may take
RADIUS = 0.15        # first trust-region radius, as a share of each range
POLISH = 4           # runs the knobs' fit may take after the search, its start among them


class Knobs:
    """The calibration knobs' part of the weighted residuals r = (model -
    measured) / sigma: ``jac`` their columns of the weighted Jacobian at the
    model without the effect (values ``base``). A knob multiplies
    microparameters, so its signature is taken as an elasticity, d ln(value)
    / d ln(knob), the same at any run as at the base: for the stiffness knob
    on a modulus that is exact in a quasi-static test (every stiffness times
    k gives every modulus times k, whatever an effect did to it, and leaves
    the stresses at failure as they were). The base's columns alone would
    re-fit a modulus an effect has halved by half the step it needs. Rows
    where a value is not positive keep their base columns, linear."""

    def __init__(self, jac, base, measured, sigma):
        self.jac, self.base, self.measured, self.sigma = jac, base, measured, sigma

    def _model(self, r):
        model = self.measured + r * self.sigma
        return model, (self.base > 0) & (model > 0) & (self.measured > 0)

    def at(self, r):
        """Their columns at a run with residuals ``r``."""
        model, ok = self._model(r)
        ratio = np.ones(len(r))
        ratio[ok] = model[ok] / self.base[ok]
        return self.jac * ratio[:, None]

    def step(self, r):
        """The change of the knobs' logarithms that best cancels ``r``,
        solved on the logarithms of the values (exact where each value is a
        power of the knobs): rows weighted by measured / sigma, as r near the
        fit."""
        model, ok = self._model(r)
        a, b = self.jac.copy(), r.copy()
        a[ok] *= (self.measured[ok] / self.base[ok])[:, None]
        b[ok] = self.measured[ok] / self.sigma[ok] * np.log(model[ok] / self.measured[ok])
        return -np.linalg.pinv(a) @ b


def search(fun, x, knobs, q, lo, hi, evals=EVALS):
    """The point to run after searching the effect's coordinates x[:q] from
    ``x``, the knobs x[q:] held in the runs and re-fitted linearly to each:
    ``fun(x)`` the weighted residuals of a run (NaN where it gave no value:
    such a trial scores inf), ``knobs`` their action on the residuals
    (Knobs, or any object with its ``at`` and ``step``). Returns x with the best
    coordinates found and the knobs re-fitted to their run (left as they
    were where it gave no value)."""
    span = hi[:q] - lo[:q]

    def point(u):
        out = x.copy()
        out[:q] = np.clip(lo[:q] + u * span, lo[:q], hi[:q])
        return out

    def misfit(u):
        r = fun(point(u))
        if not np.isfinite(r).all():
            return np.inf
        return float(np.sum((projector(knobs.at(r)) @ r) ** 2))

    start = (x[:q] - lo[:q]) / span
    # COBYQA returns the best point it evaluated, the start among them
    found = optimize.minimize(misfit, start, method="COBYQA", bounds=[(0.0, 1.0)] * q,
                              options=dict(maxfev=evals, initial_tr_radius=RADIUS))
    out = point(found.x)
    r = fun(out)
    if np.isfinite(r).all():
        out[q:] = np.clip(out[q:] + knobs.step(r), lo[q:], hi[q:])
    return out


def polish(fun, x, knobs, q, lo, hi, evals=POLISH):
    """``x`` with its knobs x[q:] fitted by re-runs, the effect's coordinates
    x[:q] held (fit_by_reruns, the knobs' columns at each run ``knobs.at``
    its Jacobian). ``fun``, ``lo``, ``hi`` as for search."""
    move = np.arange(len(x)) >= q
    return fit_by_reruns(fun, x, lambda r: knobs.at(r), move, lo, hi, evals)


def fit_by_reruns(fun, x, jac_at, move, lo, hi, evals=POLISH):
    """``x`` with the coordinates ``move`` (a mask) fitted by re-runs and the
    rest held: a trust-region least-squares fit (scipy's trf, which keeps a
    step only where its run lowers the misfit and shrinks its region where a
    run gives no value), ``jac_at(r)`` the moved coordinates' columns at a run
    with residuals r its Jacobian. ``fun``, ``lo``, ``hi`` as for search; at
    most ``evals`` runs, ``x``'s own (the first) among them. Returns ``x``
    itself where its run gave no value."""
    def at(z):
        out = x.copy()
        out[move] = z
        return out
    start = np.clip(x[move], lo[move], hi[move])
    if not np.isfinite(fun(at(start))).all():
        return x
    found = optimize.least_squares(lambda z: fun(at(z)), start,
                                   jac=lambda z: jac_at(fun(at(z))),
                                   bounds=(lo[move], hi[move]), max_nfev=evals, xtol=1e-3,
                                   ftol=1e-3)
    return at(found.x)
