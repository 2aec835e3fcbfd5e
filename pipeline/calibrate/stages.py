"""Calibration of a study's microparameters on lab measurements at one angle.

Staged as the seed paper does it: deformability first (one modulus scale for
all three contact families, fitted to Young's modulus), then strength (scales of
the bond strength, residual friction and bond cohesion, fitted together to UCS,
Brazilian strength and the Mohr-Coulomb cohesion and friction angle).
The knobs (pipeline.spec.knobs) multiply the study's starting microparameters.

Every virtual test goes through the study's task cache: a re-run, or a sweep
that uses the calibrated material, recomputes nothing it has already seen.
"""
import math
import time

import numpy as np
from scipy import optimize

from pipeline.calibrate.evaluation import AngleEvaluator
from pipeline.spec.knobs import KNOBS, knob_acts, scaled_material
from pipeline.spec.measurements import calibration_targets
from pipeline.spec.points import TESTS
from pipeline.spec.study_calibration import ROUNDS

# Deformability first: E* sets E_t50, which the strength knobs barely move.
# Then strength, all four quantities together, because no knob moves one alone:
# the residual friction and the bonded fraction set the ratio of UCS to
# Brazilian strength (at paper resolution the friction's hold on it saturates,
# and only the bonded fraction moves it far enough), and only trading the bond
# cohesion against the bond strength tilts the Mohr-Coulomb envelope. The
# measured sensitivities behind this are in docs/modelling.md (Calibration); the
# bond friction angle is saturated there and not fitted. The stages repeat until
# all five quantities agree. A knob that scales nothing in a study's material (a
# fracture energy scale on brittle bonds) is left out of its stages
# (study_stages).
STAGES = (("deformability", ("emod_scale",), ("youngs_modulus",)),
          ("strength", ("strength_scale", "friction_scale", "cohesion_scale",
                        "bonded_fraction_scale", "fracture_energy_scale"),
           ("ucs", "tensile_strength", "cohesion", "friction_angle")))
STAGE_TESTS = {"youngs_modulus": ("ucs",), "ucs": ("ucs",),
               "tensile_strength": ("brazilian",), "cohesion": TESTS,
               "friction_angle": TESTS}
WALL = 10.0          # misfit reported for a point outside the knobs' ranges
DIFF_STEP = 0.1      # finite-difference step in log knob (10 %)
GOAL = 0.035         # a stage stops once every misfit is within 3.5 %: one packing's
                     # peak stress moves by about that between neighbouring parameters
# a calibration within it stands for the rock; beyond it the model misses the lab
# at the calibration angle itself, and the loop refuses to diagnose it
TOLERANCE = 0.05
# a disc that peaked with no central crack broke at a loading point: the ISRM
# method rejects the test, and its peak is a contact strength
PLATEN_NOTE = "a Brazilian disc broke at a platen: its peak is not the tensile strength"


def study_stages(material, stages=STAGES):
    """``stages`` without the knobs that scale nothing in the user-unit
    ``material``: their Jacobian column would be zero at the price of a batch
    of virtual tests per Jacobian."""
    return tuple((name, tuple(k for k in names if knob_acts(k, material)), quantities)
                 for name, names, quantities in stages)


class _Converged(Exception):
    """Every quantity of a stage is within GOAL: stop early (a DEM run costs
    seconds to minutes; a further digit of agreement is noise)."""


class _Stage:
    """One calibration stage as a least-squares problem in log-knob space: the
    relative misfits of its quantities, evaluated in batches."""

    def __init__(self, name, names, quantities, knobs, targets, study, ev, history, log,
                 jacobian=None):
        self.name, self.names, self.quantities = name, names, quantities
        self.fixed_jac = None if jacobian is None else np.asarray(jacobian, float)
        self.last_jac = self.fixed_jac
        self.knobs, self.targets, self.study, self.ev = knobs, targets, study, ev
        self.history, self.log = history, log
        self.tests = tuple(t for t in TESTS
                           if any(t in STAGE_TESTS[q] for q in quantities))
        self.seen = {}
        self.exact = {}
        self.goal = GOAL
        self.hi = np.log([KNOBS[n].hi for n in names])
        # least_squares asks for the Jacobian at each accepted point after its
        # value: when the point and its steps fit on the workers together (the
        # one-knob, one-test deformability stage on 2 workers), submitting them
        # as one batch halves the stage's wall time; the steps of a point it
        # does not go on from (the last one) are runs of a worker that would idle
        self.ahead = jacobian is None and ev.fits_at_once(len(names) + 1, self.tests)

    def trial(self, logx):
        return dict(self.knobs, **{n: float(math.exp(v)) for n, v in zip(self.names, logx)})

    def residuals(self, points):
        """Relative misfits at each point (rows); a knob outside its range or
        a failed run is a wall of large misfits, not a crash."""
        todo, mats = [], []
        for x in points:
            key = tuple(np.round(x, 12))
            if key in self.seen:
                continue
            # the exact point is kept: a knob off in its 12th digit is another
            # task, and a DEM peak stress is chaotic at that level
            self.exact[key] = x
            try:
                mats.append(scaled_material(self.study.material, self.trial(x)))
                todo.append(key)
            except ValueError:
                self.seen[key] = np.full(len(self.quantities), WALL)
        for key, model in zip(todo, self.ev.batch(mats, self.tests) if mats else []):
            if "failed" in model:
                self.log(f"  {self.name}: a run failed ({model['failed']}); treated as a wall")
                self.seen[key] = np.full(len(self.quantities), WALL)
                continue
            r = np.array([(model[q] - self.targets[q]) / self.targets[q]
                          for q in self.quantities])
            self.seen[key] = r
            trial = self.trial(self.exact[key])
            self.history.append(dict(stage=self.name, knobs=trial, model=model,
                                     residual=dict(zip(self.quantities, r.tolist()))))
            self.log(f"  {self.name}: " + ", ".join(f"{n} {trial[n]:.4g}" for n in self.names)
                     + " -> " + ", ".join(f"{q} {model[q]:.4g} ({100 * e:+.1f} %)"
                                          for q, e in zip(self.quantities, r))
                     + (f" [{PLATEN_NOTE}]" if model.get("brazilian_platen_failures") else ""))
        if any(np.max(np.abs(self.seen[k])) <= self.goal for k in todo):
            raise _Converged        # any point of the batch, a Jacobian step included
        return [self.seen[tuple(np.round(x, 12))] for x in points]

    def fun(self, logx):
        x = np.asarray(logx, float)
        return self.residuals([x] + (self.steps(x)[1] if self.ahead else []))[0]

    def steps(self, x):
        """Forward steps of DIFF_STEP in every log knob, backwards from an upper
        bound (e.g. a bonded fraction of 1): (step sizes, points)."""
        h = np.where(x + DIFF_STEP <= self.hi, DIFF_STEP, -DIFF_STEP)
        return h, [x + h[i] * np.eye(len(x))[i] for i in range(len(x))]

    def jac(self, logx):
        """Forward differences over steps of DIFF_STEP in every log knob, as
        one batch: a DEM peak stress is a rough function of the
        microparameters (a different crack path is a small jump), so a step at
        machine precision would measure noise. A Jacobian handed over from a
        coarser resolution is used as it is (a chord method: one batch per
        step instead of n + 1), since the relative sensitivities change little
        with the particle size."""
        if self.fixed_jac is not None:
            return self.fixed_jac
        x = np.asarray(logx, float)
        h, pts = self.steps(x)
        r0 = self.residuals([x])[0]
        self.last_jac = np.column_stack([(r - r0) / hi for r, hi in
                                         zip(self.residuals(pts), h)])
        return self.last_jac

    def best(self):
        """Knobs of the lowest misfit seen (the optimiser's last point need not be)."""
        best = min(self.seen, key=lambda k: float(np.sum(self.seen[k] ** 2)))
        return self.trial(self.exact[best])


def calibrate(study, measurements, client, cache_dir, angle=0.0, packings=1,
              brazilian_packings=None, start=None, jacobians=None, rounds=ROUNDS,
              tolerance=TOLERANCE, max_evals=8, stages=None, log=print):
    """Fit the KNOBS to the lab values at ``angle``, stage by stage, repeating the
    stages (at most ``rounds`` times) until every quantity is within
    ``tolerance``. The model values are means over ``packings`` packings, the
    Brazilian strength over ``brazilian_packings`` [packings]. Returns a result
    dict with the knobs, the calibrated material, the model and lab values, and
    the run counts. ``start`` (knob values) is the first guess and
    ``jacobians`` ({stage: matrix in log knobs}) the sensitivities, both e.g.
    from a calibration at a coarser resolution. ``stages`` default to the
    study's (study_stages)."""
    t0 = time.perf_counter()
    stages = study_stages(study.material) if stages is None else stages
    targets, confs, derived = calibration_targets(measurements, angle)
    if derived:
        log(f"  cohesion {targets['cohesion']:.4g} MPa and friction angle "
            f"{targets['friction_angle']:.4g} deg at {angle:g} deg: the Mohr-Coulomb fit of "
            "the file's peak stresses (it has no envelope rows there)")
    ev = AngleEvaluator(study, client, cache_dir, angle, confs, packings, brazilian_packings)
    knobs = {k: 1.0 for k in KNOBS}
    knobs.update(start or {})
    history = []
    # only the handed-over Jacobians that fit a stage as it is now are used, and
    # only they are passed on with the result
    handed = {name: jac for name, names, quantities in stages
              if (jac := _fitting((jacobians or {}).get(name), names, quantities)) is not None}
    found = dict(handed)
    for _ in range(rounds):
        for name, names, quantities in stages:
            stage = _Stage(name, names, quantities, knobs, targets, study, ev, history, log,
                           handed.get(name))
            x0 = np.log([knobs[n] for n in names])
            lo = np.log([KNOBS[n].lo for n in names])
            hi = np.log([KNOBS[n].hi for n in names])
            try:
                optimize.least_squares(stage.fun, np.clip(x0, lo + 1e-9, hi - 1e-9),
                                       jac=stage.jac, bounds=(lo, hi), x_scale=1.0,
                                       xtol=2e-3, ftol=1e-3, max_nfev=max_evals)
            except _Converged:
                pass
            knobs = stage.best()
            if stage.last_jac is not None:
                found[name] = stage.last_jac.tolist()
        model = ev.batch([scaled_material(study.material, knobs)])[0]
        fitted = [q for _, _, qs in stages for q in qs]
        if "failed" not in model and all(abs(model[q] - targets[q]) <= tolerance * targets[q]
                                         for q in fitted):
            break
    material = scaled_material(study.material, knobs)
    model = ev.batch([material])[0]
    if "failed" in model:
        raise ValueError(f"calibration: the virtual test at the calibrated knobs failed "
                         f"({model['failed']})")
    return dict(study=study.name, resolution=study.resolution, angle_deg=angle,
                packings=packings, brazilian_packings=ev.brazilian_packings, knobs=knobs,
                material=material, model=model, lab=targets, confinements_mpa=confs,
                runs_computed=ev.computed, runs_cached=ev.cached, evaluations=len(history),
                jacobians=found, history=history, wall_time_s=time.perf_counter() - t0)


def _fitting(jacobian, names, quantities):
    """A handed-over Jacobian, or None when it belongs to another form of the
    stage (other knobs or quantities, e.g. from before a change of STAGES)."""
    if jacobian is None or np.shape(jacobian) != (len(quantities), len(names)):
        return None
    return jacobian
