"""Whether a calibration holds on packings it was not fitted on.

A calibration's model values are means over a few packings, and its knobs
move until those means meet the lab: the packings' own errors are fitted
along with the rock. The check runs the calibrated material at the
calibration's angle on the study's next packings, which the calibration never
saw, and gives each quantity's mean there with its standard error, and how
many packings a calibration needs for its mean to resolve the tolerance."""
import math
from pathlib import Path

import numpy as np

from pipeline.calibrate.evaluation import AngleEvaluator
from pipeline.calibrate.saved import error_text, save
from pipeline.calibrate.stages import TOLERANCE
from pipeline.run.evaluator import packing_values
from pipeline.spec.envelope import mohr_coulomb
from pipeline.spec.microparameters import to_model
from pipeline.spec.points import TESTS
from pipeline.spec.quantities import PROPERTIES, RECORD_KEYS

HOLDOUT_PACKINGS = 8
HOLDOUT_RANGE = (2, 100)
# a held-out mean is said to miss only where it lies beyond the tolerance by
# more than this many of its standard errors: fewer would flag the scatter
MISS_SE = 2.0


def check_holdout_packings(n, field="--holdout"):
    lo, hi = HOLDOUT_RANGE
    if not lo <= n <= hi:
        raise ValueError(f"{field} = {n}: the number of held-out packings must be in "
                         f"[{lo}, {hi}]")
    return n


def holdout_values(study, result, client, cache_dir, packings=HOLDOUT_PACKINGS):
    """({quantity: one value per held-out packing, NaN where a run failed},
    {"computed": virtual tests run, "cached": taken from the cache}) of the
    calibrated material ``result`` on the ``packings`` packings that follow the
    calibration's own (the Brazilian's follow its own count)."""
    check_holdout_packings(packings)
    first, first_b = result["packings"], result["brazilian_packings"]
    ev = AngleEvaluator(study, client, cache_dir, result["angle_deg"],
                        result["confinements_mpa"], first + packings, first_b + packings,
                        progress=True)
    by_point = ev.evaluator.run({0: to_model(result["material"], study.effects)},
                                ev.points(TESTS))[0]
    return held_values(by_point, first, first_b), dict(computed=ev.computed,
                                                       cached=ev.cached)


def held_values(by_point, first, first_brazilian):
    """Per-packing quantities of ``by_point`` ({point: payloads in packing
    order}) from packing ``first`` on (``first_brazilian`` for the Brazilian):
    UCS and E of each UCS test, the tensile strength of each disc, and the
    cohesion and friction angle of each packing's own Mohr-Coulomb fit;
    ``envelope``: (sigma_3 of each row, peak sigma_1 [row, packing])."""
    def values(test, quantity, confinement=0.0):
        runs = next(r for p, r in by_point.items()
                    if p.test == test and (test == "brazilian" or p.confinement_mpa == confinement))
        start = first_brazilian if test == "brazilian" else first
        return packing_values(runs[start:], RECORD_KEYS[quantity])

    out = dict(ucs=values("ucs", "peak_stress"), youngs_modulus=values("ucs", "youngs_modulus"),
               tensile_strength=values("brazilian", "tensile_strength"))
    confs = sorted({p.confinement_mpa for p in by_point if p.test == "triaxial"})
    peaks = np.array([out["ucs"]] + [values("triaxial", "peak_stress", c) for c in confs])
    fits = [mohr_coulomb([0.0] + confs, col) if np.all(np.isfinite(col)) else (math.nan,) * 2
            for col in peaks.T]
    out["cohesion"] = np.array([f[0] for f in fits], float)
    out["friction_angle"] = np.array([f[1] for f in fits], float)
    out["envelope"] = ([0.0] + confs, peaks)
    return out


def holdout_table(result, values, tolerance=TOLERANCE):
    """One row per calibrated quantity: lab, the calibration's own model value
    (``fitted``), the held-out ``mean`` with its standard error ``se`` over
    ``n`` packings that ran, the error and its standard error in % of the lab,
    the per-packing scatter (coefficient of variation, %), ``status`` ("holds"
    within the tolerance; "misses" beyond it by more than MISS_SE standard
    errors; "unresolved" between) and ``packings_needed``: the packings whose
    mean has a standard error of half the tolerance. The cohesion and friction
    angle are the fit of the mean peaks, as the calibration's are; their
    scatter is the per-packing fits'."""
    rows = []
    for q, prop in PROPERTIES.items():
        v = values[q][np.isfinite(values[q])]
        n = len(v)
        lab = result["lab"][q]
        mean = _envelope_of_means(values, q) if q in ("cohesion", "friction_angle") \
            else float(np.mean(v)) if n else math.nan
        sd = float(np.std(v, ddof=1)) if n > 1 else math.nan
        se = sd / math.sqrt(n) if n > 1 else math.nan
        error, error_se = 100.0 * (mean - lab) / lab, 100.0 * se / lab
        beyond = abs(error) - 100.0 * tolerance
        status = ("holds" if beyond <= 0 else "misses" if beyond > MISS_SE * error_se
                  else "unresolved")
        cv = sd / abs(mean) if mean else math.nan
        rows.append(dict(quantity=q, units=prop.units, lab=lab, fitted=result["model"][q],
                         mean=mean, se=se, n=n, error_pct=error, error_se_pct=error_se,
                         scatter_pct=100.0 * cv, status=status,
                         packings_needed=(max(1, math.ceil((2.0 * cv / tolerance) ** 2))
                                          if math.isfinite(cv) else None)))
    return rows


def _envelope_of_means(values, q):
    s3, peaks = values["envelope"]
    ok = np.all(np.isfinite(peaks), axis=0)
    if not ok.any():
        return math.nan
    c, phi, _, _ = mohr_coulomb(s3, peaks[:, ok].mean(axis=1))
    return c if q == "cohesion" else phi


def check(study, result, client_factory, folder, packings=HOLDOUT_PACKINGS):
    """Run the check on the saved calibration ``result`` (on the client that
    ``client_factory()`` returns) and record it there (``holdout``) and in
    calibration_<resolution>_holdout.csv; the record."""
    values, runs = holdout_values(study, result, client_factory(), Path(folder) / "tasks",
                                  packings)
    rows = holdout_table(result, values)
    result["holdout"] = dict(packings=packings, first_packing=result["packings"],
                             first_brazilian_packing=result["brazilian_packings"], rows=rows,
                             runs_computed=runs["computed"], runs_cached=runs["cached"])
    path = save(result, folder)
    path.with_name(f"{path.stem}_holdout.csv").write_text(holdout_csv(rows))
    return result["holdout"]


def holdout_csv(rows):
    keys = ("lab", "fitted", "mean", "se", "n", "error_pct", "error_se_pct", "scatter_pct")
    lines = [",".join(("quantity",) + keys + ("status", "packings_needed"))]
    for r in rows:
        lines.append(",".join([f"{r['quantity']}_{r['units'].lower()}",
                               *(f"{r[k]:.4g}" for k in keys), r["status"],
                               "" if r["packings_needed"] is None else str(r["packings_needed"])]))
    return "\n".join(lines) + "\n"


def drift_text(hold):
    """What a recorded check (a saved calibration's ``holdout``) found beyond the
    tolerance, as a sentence for the loop's reports, or ""."""
    beyond = [r for r in hold["rows"] if r["status"] != "holds"]
    if not beyond:
        return ""
    return (f"On {hold['packings']} packings it was not fitted on, the calibrated model "
            "itself gives " + ", ".join(f"{error_text(r)} ({r['status']})" for r in beyond)
            + f" against the lab (`calibrate --holdout {hold['packings']}`).")
