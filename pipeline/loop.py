"""The model-versus-measurement loop on DEM runs: the model at the measured
points, its sensitivities to the calibration knobs and to each candidate
effect, and the diagnosis built from them (statistics in pipeline.diagnose).

Every variant runs on the same packings as the base model, so the packing
scatter cancels in the differences; every run goes through the task cache.
"""
import math

import numpy as np

from dem_core.effects import EFFECTS, get
from pipeline.calibration import KNOBS, scaled_material
from pipeline.diagnose import rank
from pipeline.scheduler import run_cached
from pipeline.tasks import make_task, task_id
from pipeline.virtual_test import TestSpec

LOG_STEP = 0.1           # calibration knob step for the sensitivities (10 %)
DIRECT = {("ucs", "peak_stress"): "peak_stress_mpa",
          ("ucs", "youngs_modulus"): "youngs_modulus_gpa",
          ("ucs", "poisson_ratio"): "poisson_ratio",
          ("triaxial", "peak_stress"): "peak_stress_mpa",
          ("triaxial", "youngs_modulus"): "youngs_modulus_gpa",
          ("triaxial", "poisson_ratio"): "poisson_ratio",
          ("brazilian", "tensile_strength"): "tensile_strength_mpa"}


def direct_rows(measurements):
    """The measurements a single virtual test gives (envelope rows are fits of
    the peak stresses, so they would count the same evidence twice)."""
    return [m for m in measurements if (m.test, m.quantity) in DIRECT]


def trial_value(effect):
    """(parameter, value) an effect is switched on at to measure its
    signature: its first parameter halfway from the off-value to the farther
    bound."""
    p = effect.parameters[0]
    far = p.lo if abs(p.lo - p.off) > abs(p.hi - p.off) else p.hi
    return p.name, p.off + 0.5 * (far - p.off)


class PointModel:
    """The study's model at the measured points, for any material and effects."""

    def __init__(self, study, rows, client, cache_dir):
        self.study, self.rows, self.client, self.cache = study, rows, client, cache_dir
        self.tests = sorted({(m.test, m.angle_deg, 0.0 if m.test != "triaxial"
                              else m.confinement_mpa) for m in rows})
        self.computed = 0

    def _tasks(self, material, effects):
        s = self.study
        out = {}
        for test, angle, conf in self.tests:
            for k in range(s.packings):
                spec = TestSpec(test=test, angle_deg=angle, confinement_mpa=conf, packing=k,
                                resolution=s.resolution, mica_thickness_mm=s.mica_thickness_mm,
                                quartz_thickness_mm=s.quartz_thickness_mm,
                                platen_speed=s.platen_speed, seed_base=s.seed,
                                radii_mm=s.radii_mm)
                out[(test, angle, conf, k)] = make_task(spec, material, effects)
        return out

    def evaluate(self, variants):
        """{label: (material, effects)} -> {label: (mean (n,), packing std (n,))},
        all variants submitted as one batch."""
        per = {label: self._tasks(*v) for label, v in variants.items()}
        every = {task_id(t): t for tasks in per.values() for t in tasks.values()}
        payloads, computed = run_cached(self.client, self.cache, every)
        self.computed += computed
        out = {}
        for label, tasks in per.items():
            recs = {key: payloads[task_id(t)] for key, t in tasks.items()}
            mean, std = [], []
            for m in self.rows:
                conf = 0.0 if m.test != "triaxial" else m.confinement_mpa
                vals = np.array([recs[(m.test, m.angle_deg, conf, k)]["record"]
                                 [DIRECT[(m.test, m.quantity)]]
                                 if recs[(m.test, m.angle_deg, conf, k)]["status"] == "ok"
                                 else math.nan for k in range(self.study.packings)], float)
                ok = vals[np.isfinite(vals)]
                mean.append(ok.mean() if len(ok) else math.nan)
                std.append(ok.std(ddof=1) if len(ok) > 1 else 0.0)
            out[label] = (np.array(mean), np.array(std))
        return out


def diagnose(study, measurements, client, cache_dir, candidates=None, knobs=None,
             default_rel_std=0.05):
    """Rank the candidate effects (default: the whole library) as explanations
    of the misfit between the study's model and the measurements, with the
    calibration knobs (default: all of pipeline.calibration's stages) allowed to
    re-adjust. Returns a dict: verdict, ranking rows, the runs made."""
    from pipeline.calibration import STAGES
    rows = direct_rows(measurements)
    if not rows:
        raise ValueError("the measurements have no ucs, triaxial or brazilian rows to "
                         "diagnose (envelope rows are fits of the peak stresses)")
    knobs = knobs or [k for _, names, _ in STAGES for k in names]
    names = candidates or list(EFFECTS)
    effects = {n: get(n) for n in names}
    base_effects = dict(study.effects or {})
    pm = PointModel(study, rows, client, cache_dir)
    variants = {"base": (study.material, base_effects)}
    for k in knobs:
        variants[f"knob:{k}"] = (scaled_material(study.material,
                                                 {k: math.exp(LOG_STEP)}), base_effects)
    trials = {}
    for n, e in effects.items():
        pname, value = trial_value(e)
        trials[n] = (pname, value)
        variants[f"effect:{n}"] = (study.material, dict(base_effects, **{n: {pname: value}}))
    out = pm.evaluate(variants)
    base, scatter = out["base"]
    measured = np.array([m.value for m in rows])
    meas_std = np.array([m.std if m.std > 0 else default_rel_std * abs(m.value)
                         for m in rows])
    sigma = np.hypot(meas_std, scatter)
    cal = np.column_stack([(out[f"knob:{k}"][0] - base) / LOG_STEP for k in knobs])
    sens, bounds = {}, {}
    for n, e in effects.items():
        pname, value = trials[n]
        p = next(q for q in e.parameters if q.name == pname)
        sens[n] = (out[f"effect:{n}"][0] - base) / (value - p.off)
        bounds[n] = (p.lo - p.off, p.hi - p.off)
    verdict, ranking = rank(base - measured, sigma, cal, sens, bounds)
    for r in ranking:
        pname, _ = trials[r["effect"]]
        p = next(q for q in effects[r["effect"]].parameters if q.name == pname)
        r["parameter"] = pname
        r["implied_value"] = p.off + r["implied_change"] if math.isfinite(
            r["implied_change"]) else math.nan
    return dict(verdict=verdict, ranking=ranking, knobs=knobs, trials=trials,
                runs_computed=pm.computed, points=len(rows),
                residual=(base - measured).tolist(), sigma=sigma.tolist())
