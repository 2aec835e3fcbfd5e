"""Calibration of a study's microparameters on lab measurements at one angle.

Staged as the seed paper does it: deformability first (one modulus scale for
all three contact families, fitted to Young's modulus), then strength (scales of
the bond strength, residual friction and bond cohesion, fitted together to UCS,
Brazilian strength and the Mohr-Coulomb cohesion and friction angle).
The knobs multiply the study's starting microparameters, so the ratios between
mica, quartz and mica-quartz contacts stay as the study gives them.

Every virtual test goes through the study's task cache: a re-run, or a sweep
that uses the calibrated material, recomputes nothing it has already seen.
"""
import copy
from dataclasses import dataclass
import hashlib
import json
import math
from pathlib import Path
import time

import numpy as np
from scipy import optimize

from dem_core import MODEL_VERSION
from dem_core.material import FAMILIES
from pipeline.measurements import load_measurements
from pipeline.properties import mohr_coulomb
from pipeline.resolution import RESOLUTIONS
from pipeline.scheduler import run_cached
from pipeline.tasks import make_task, task_id

ALL_TESTS = ("ucs", "triaxial", "brazilian")


@dataclass(frozen=True)
class Knob:
    fields: tuple       # the family fields it multiplies
    lo: float
    hi: float
    doc: str


KNOBS = {
    "emod_scale": Knob(("emod_gpa",), 0.01, 1000.0, "multiplies every family's E* [GPa]"),
    "strength_scale": Knob(("tensile_strength_mpa", "cohesion_mpa"), 0.01, 100.0,
                           "multiplies every family's bond tensile strength and cohesion"),
    "cohesion_scale": Knob(("cohesion_mpa",), 0.01, 100.0,
                           "multiplies every family's bond cohesion [MPa] (again)"),
    "friction_angle_scale": Knob(("friction_angle_deg",), 0.1, 8.0,
                                 "multiplies every family's bond friction angle [deg]"),
    "bonded_fraction_scale": Knob(("bonded_fraction",), 0.05, 1.16,
                                  "multiplies every family's bonded fraction"),
    "kratio_scale": Knob(("kratio",), 0.1, 10.0, "multiplies every family's k_n / k_s"),
    "friction_scale": Knob(("friction",), 0.1, 100.0,
                           "multiplies every family's residual friction coefficient"),
}
# Deformability first: E* sets E_t50, which the strength knobs barely move (the
# bond cohesion most, -0.14 per log unit). Then strength, all four quantities
# together, because no knob moves one alone. Measured on the quick quartz
# schist (d log quantity / d log knob, steps of +22 %, means of three packings;
# the paper resolution's are in results/quartz_schist/README.md):
#                    UCS    sigma_t    c      phi
#   strength_scale   +0.82  +0.54   +0.61  +0.13
#   friction_scale   +0.52  -0.13   +0.48  -0.08
#   cohesion_scale   +0.32  +0.18   -0.02  +0.25
#   friction_angle   +0.10  -0.01   +0.04  +0.03   (saturated: not fitted)
# The residual friction of the slits and broken elements sets the ratio of UCS
# to Brazilian strength; the Mohr-Coulomb cohesion follows UCS unless the bond
# cohesion trades against the bond strength, which tilts the envelope (less
# bond cohesion, more strength: higher c, lower phi). A stage that fits the
# envelope with the bond cohesion and friction angle alone cannot raise c (the
# paper calibration stalled there at c -5.1 %). The stages repeat until all
# five quantities agree.
STAGES = (("deformability", ("emod_scale",), ("youngs_modulus",)),
          ("strength", ("strength_scale", "friction_scale", "cohesion_scale"),
           ("ucs", "tensile_strength", "cohesion", "friction_angle")))
STAGE_TESTS = {"youngs_modulus": ("ucs",), "ucs": ("ucs",),
               "tensile_strength": ("brazilian",), "cohesion": ALL_TESTS,
               "friction_angle": ALL_TESTS}
WALL = 10.0          # misfit reported for a point outside the knobs' ranges
DIFF_STEP = 0.1      # finite-difference step in log knob (10 %)
ROUNDS = 2           # default number of times the stages repeat
GOAL = 0.035         # a stage stops once every misfit is within 3.5 %: one packing's
                     # peak stress moves by about that between neighbouring parameters
# a disc that peaked with no central crack broke at a loading point: the ISRM
# method rejects the test, and its peak is a contact strength
PLATEN_NOTE = "a Brazilian disc broke at a platen: its peak is not the tensile strength"
# quantity -> (unit, paper's Table 4 PFC2D value at 0 deg)
QUANTITIES = {"ucs": ("MPa", 57.5), "youngs_modulus": ("GPa", 32.3),
              "cohesion": ("MPa", 10.54), "friction_angle": ("deg", 53.8),
              "tensile_strength": ("MPa", 6.77)}


def scaled_material(base, knobs):
    """The base user-unit material with each knob applied to all families;
    ValueError naming the knob when a value is out of its range or would push a
    microparameter out of its own."""
    out = copy.deepcopy(base)
    for name, value in knobs.items():
        if name not in KNOBS:
            raise ValueError(f"calibration knob {name!r} is unknown; allowed: "
                             f"{', '.join(KNOBS)}")
        k = KNOBS[name]
        if not k.lo <= value <= k.hi:
            raise ValueError(f"calibration knob {name} = {value:g} is outside the allowed "
                             f"range [{k.lo:g}, {k.hi:g}]")
        for fam in FAMILIES:
            for f in k.fields:
                out[fam][f] *= value
    for fam in FAMILIES:
        if out[fam]["friction_angle_deg"] > 89.0:
            raise ValueError(f"friction_angle_scale makes material.{fam}.friction_angle_deg "
                             f"{out[fam]['friction_angle_deg']:.1f} deg, above the allowed 89")
    return out


def lab_targets(path, angle):
    """{quantity: lab value} at ``angle`` from a measurements CSV, plus the
    triaxial confinements measured there [MPa]."""
    rows = [m for m in load_measurements(path) if m.angle_deg == angle]
    names = {("ucs", "peak_stress"): "ucs", ("ucs", "youngs_modulus"): "youngs_modulus",
             ("brazilian", "tensile_strength"): "tensile_strength",
             ("envelope", "cohesion"): "cohesion",
             ("envelope", "friction_angle"): "friction_angle"}
    targets = {names[(m.test, m.quantity)]: m.value for m in rows
               if (m.test, m.quantity) in names}
    missing = [q for q in QUANTITIES if q not in targets]
    if missing:
        raise ValueError(f"{Path(path).name}: calibration at {angle:g} deg needs "
                         f"{', '.join(missing)} (no such row)")
    confs = sorted(m.confinement_mpa for m in rows
                   if m.test == "triaxial" and m.quantity == "peak_stress")
    if not confs:
        raise ValueError(f"{Path(path).name}: calibration at {angle:g} deg needs "
                         "triaxial peak_stress rows for the Mohr-Coulomb envelope")
    return targets, confs


class Evaluator:
    """Model properties at one angle for a batch of materials: per material the
    mean over the packings of UCS, E_t50 and Brazilian strength, and the
    Mohr-Coulomb fit of the mean peak stresses. The Brazilian strength may
    average more packings (``brazilian_packings``) than the rest: it scatters
    most between packings and costs least. A batch is submitted at once,
    so the workers stay busy (a finite-difference Jacobian is one batch); runs
    go through the task cache."""

    def __init__(self, study, client, cache_dir, angle, confinements, packings,
                 brazilian_packings=None):
        self.study, self.client, self.cache = study, client, Path(cache_dir)
        self.angle, self.confs, self.packings = angle, tuple(confinements), packings
        self.brazilian_packings = brazilian_packings or packings
        self.computed = 0
        self.cached = 0

    def specs(self, tests):
        out = [("ucs", 0.0)] if "ucs" in tests else []
        out += [("triaxial", c) for c in self.confs] if "triaxial" in tests else []
        return out + ([("brazilian", 0.0)] if "brazilian" in tests else [])

    def packings_of(self, test):
        return self.brazilian_packings if test == "brazilian" else self.packings

    def tasks(self, material, tests):
        s = self.study
        out = {}
        for test, c in self.specs(tests):
            for k in range(self.packings_of(test)):
                task = make_task(s.spec(test, self.angle, c, k), material, s.effects)
                out[task_id(task)] = task
        return out

    def fits_at_once(self, materials, tests):
        """Whether a batch of ``materials`` runs in one round of the workers."""
        slots = sum(self.client.nthreads().values())
        return materials * sum(self.packings_of(t) for t, _ in self.specs(tests)) <= slots

    def batch(self, materials, tests=ALL_TESTS):
        per = [self.tasks(m, tests) for m in materials]
        every = {tid: t for tasks in per for tid, t in tasks.items()}
        payloads, computed = run_cached(self.client, self.cache, every)
        self.computed += computed
        self.cached += len(every) - computed
        return [self._properties([payloads[tid] for tid in tasks]) for tasks in per]

    def _properties(self, payloads):
        failed = [p["reason"] for p in payloads if p["status"] != "ok"]
        if failed:
            return dict(failed=failed[0])
        recs = [p["record"] for p in payloads]
        out = {}
        ucs = [r for r in recs if r["test"] == "ucs"]
        if ucs:
            out["ucs"] = float(np.mean([r["peak_stress_mpa"] for r in ucs]))
            out["youngs_modulus"] = float(np.mean([r["youngs_modulus_gpa"] for r in ucs]))
        braz = [r for r in recs if r["test"] == "brazilian"]
        if braz:
            out["tensile_strength"] = float(np.mean([r["tensile_strength_mpa"] for r in braz]))
            out["brazilian_platen_failures"] = sum(r.get("central_cracks_at_peak", 1) == 0
                                                   for r in braz)
        tri = [r for r in recs if r["test"] == "triaxial"]
        if tri and ucs:
            s3 = [0.0] + list(self.confs)
            s1 = [out["ucs"]] + [float(np.mean([r["peak_stress_mpa"] for r in tri
                                                if r["confinement_mpa"] == c]))
                                 for c in self.confs]
            out["peak_stress"] = dict(zip(s3, s1))
            out["cohesion"], out["friction_angle"], _, _ = mohr_coulomb(s3, s1)
        return out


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
        self.tests = tuple(t for t in ALL_TESTS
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
              tolerance=0.05, max_evals=8, stages=STAGES, log=print):
    """Fit the KNOBS to the lab values at ``angle``, stage by stage, repeating the
    stages (at most ``rounds`` times) until every quantity is within
    ``tolerance``. The model values are means over ``packings`` packings, the
    Brazilian strength over ``brazilian_packings`` [packings]. Returns a result
    dict with the knobs, the calibrated material, the model and lab values, and
    the run counts. ``start`` (knob values) is the first guess and
    ``jacobians`` ({stage: matrix in log knobs}) the sensitivities, both e.g.
    from a calibration at a coarser resolution."""
    t0 = time.perf_counter()
    targets, confs = lab_targets(measurements, angle)
    ev = Evaluator(study, client, cache_dir, angle, confs, packings, brazilian_packings)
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


def calibration_table(result):
    """Rows of the paper's Table 4 comparison: quantity, lab, paper_pfc2d,
    model, error_pct (model versus lab), and a ``note`` on a tensile strength
    from a disc that broke at a platen."""
    rows = []
    for q, (unit, paper) in QUANTITIES.items():
        lab, model = result["lab"][q], result["model"][q]
        rows.append(dict(quantity=q, units=unit, lab=lab, paper_pfc2d=paper, model=model,
                         error_pct=100.0 * (model - lab) / lab))
        if q == "tensile_strength" and result["model"].get("brazilian_platen_failures"):
            rows[-1]["note"] = PLATEN_NOTE
    return rows


def _table_csv(result):
    lines = ["quantity,lab,paper_pfc2d,model,error_pct"]
    for r in calibration_table(result):
        lines.append(f"{r['quantity']}_{r['units'].lower()},{r['lab']:.4g},"
                     f"{r['paper_pfc2d']:.4g},{r['model']:.4g},{r['error_pct']:.2f}")
    return "\n".join(lines) + "\n"


def finest_first():
    """The resolution names, finest particles first."""
    return sorted(RESOLUTIONS, key=lambda name: RESOLUTIONS[name].radius_scale)


def save(result, folder):
    """calibration_<resolution>.json (knobs, material, history) and .csv (the
    Table 4 layout) in ``folder``; calibration.csv is the table of the finest
    resolution calibrated so far. Returns the json path."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    json_path = saved_path(folder, result["resolution"])
    json_path.write_text(json.dumps(result, indent=1, sort_keys=True, default=_plain))
    json_path.with_suffix(".csv").write_text(_table_csv(result))
    for res in finest_first():
        path = saved_path(folder, res)
        if path.is_file():
            (folder / "calibration.csv").write_text(_table_csv(json.loads(path.read_text())))
            break
    return json_path


def _plain(v):
    if hasattr(v, "item"):
        return v.item()
    raise TypeError(f"not JSON serialisable: {type(v)}")


def calibration_key(study):
    """What fixes a calibration's outcome: the starting material, the lab file's
    contents, the specimen and loading settings, the resolution, the stages and
    the model version (not the code digest: a refactor must not force a
    recalibration; a physics change bumps MODEL_VERSION)."""
    cal = study.calibration
    inputs = dict(
        material=study.material, lab=Path(cal["measurements"]).read_text(),
        angle=cal["angle_deg"], packings=cal["packings"], start=cal.get("start"),
        resolution=study.resolution,
        radii=study.radii_mm, mica=study.mica_thickness_mm,
        quartz=study.quartz_thickness_mm, speed=study.platen_speed, seed=study.seed,
        stages=STAGES, model=MODEL_VERSION)
    if study.effects:
        inputs["effects"] = study.effects
    if study.brazilian_jaws != "flat":
        inputs["jaws"] = study.brazilian_jaws
    if cal["brazilian_packings"] != cal["packings"]:
        inputs["brazilian_packings"] = cal["brazilian_packings"]
    if cal["rounds"] != ROUNDS:
        inputs["rounds"] = cal["rounds"]
    blob = json.dumps(inputs, sort_keys=True, default=list)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def saved_path(folder, resolution):
    return Path(folder) / f"calibration_{resolution}.json"


def load_saved(study, folder):
    """The saved calibration of this study at its resolution, or None when
    there is none or it was made from other inputs."""
    result = _read_saved(folder, study.resolution)
    return result if result and result.get("key") == calibration_key(study) else None


def _read_saved(folder, resolution):
    """The calibration saved at ``resolution`` whatever its inputs, or None
    when there is none or the file is unreadable."""
    path = saved_path(folder, resolution)
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text())
    except ValueError:
        return None


def warm_start(study, folder):
    """Where to start a calibration: the saved one at this resolution made from
    other inputs (after a model change, the old knobs are the best guess), else
    the saved one of the same study at another resolution (a finer resolution
    starts where the coarse one ended, with its sensitivities), or None.

    A stale calibration that recorded the other resolutions' knobs when it was
    made (``reference_knobs``) is shifted by how much an up-to-date calibration
    there has moved since: the coarse recalibration is cheap, and what an input
    change does to the knobs carries over between resolutions far better than
    the old fine knobs do (the quartz schist's switch to curved Brazilian jaws:
    6 paper evaluations from the shifted knobs, against 27 from the quick ones
    before)."""
    stale = _read_saved(folder, study.resolution)
    if stale and stale.get("knobs"):
        return _shifted(stale, study, folder)
    for res in ("quick", "paper", "tiny"):
        if res == study.resolution:
            continue
        other = load_saved(study.with_resolution(res), folder)
        if other is not None:
            return other
    return None


def _shifted(stale, study, folder):
    for res, then in sorted(stale.get("reference_knobs", {}).items()):
        now = load_saved(study.with_resolution(res), folder) if res in RESOLUTIONS else None
        if now is None or now["knobs"] == then:
            continue
        knobs = {k: v * now["knobs"].get(k, 1.0) / then.get(k, 1.0)
                 for k, v in stale["knobs"].items()}
        return dict(stale, knobs=knobs, shifted_by=res)
    return stale


def reference_knobs(study, folder):
    """{resolution: knobs} of the up-to-date calibrations at the other
    resolutions, recorded with a new calibration for warm_start."""
    out = {}
    for res in RESOLUTIONS:
        if res != study.resolution:
            saved = load_saved(study.with_resolution(res), folder)
            if saved is not None:
                out[res] = saved["knobs"]
    return out


def ensure_calibrated(study, folder, client_factory, log=print, force=False):
    """The study's calibration at its resolution: loaded when saved from the
    same inputs, otherwise run (through the task cache) and saved."""
    if not force:
        saved = load_saved(study, folder)
        if saved is not None:
            log(f"calibration: using {saved_path(folder, study.resolution)}")
            return saved
    cal = study.calibration
    warm = warm_start(study, folder)
    log(f"calibration on {Path(cal['measurements']).name} at {cal['angle_deg']:g} deg, "
        f"'{study.resolution}' resolution, {cal['packings']} packing(s)"
        + (f" ({cal['brazilian_packings']} for the Brazilian strength)"
           if cal["brazilian_packings"] != cal["packings"] else "")
        + (f", starting from the '{warm['resolution']}' calibration" if warm else "")
        + (f" shifted by the '{warm['shifted_by']}' one's change since"
           if warm and warm.get("shifted_by") else ""))
    result = calibrate(study, cal["measurements"], client_factory(), Path(folder) / "tasks",
                       angle=cal["angle_deg"], packings=cal["packings"],
                       brazilian_packings=cal["brazilian_packings"], rounds=cal["rounds"],
                       start=warm["knobs"] if warm else cal.get("start"),
                       jacobians=warm["jacobians"] if warm else None, log=log)
    result["key"] = calibration_key(study)
    result["reference_knobs"] = reference_knobs(study, folder)
    save(result, folder)
    return result
