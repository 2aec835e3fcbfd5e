"""A calibration's results: the Table 4 comparison (model against lab), the
saved files, the key that says whether a saved calibration still fits its
study, warm starts, and ``ensure_calibrated``, which loads or runs one."""
import hashlib
import json
import math
from pathlib import Path

from dem_core import MODEL_VERSION
from dem_core.effects import get
from pipeline.calibrate.stages import PLATEN_NOTE, TOLERANCE, calibrate, study_stages
from pipeline.run.cache import json_default
from pipeline.spec.quantities import PROPERTIES
from pipeline.spec.resolution import RESOLUTIONS, finest_first
from pipeline.spec.study_calibration import ROUNDS


def calibration_table(result):
    """Rows of the calibration's comparison (the seed paper's Table 4 layout):
    quantity, units, lab, model, error_pct (model versus lab), ``missed``
    (beyond TOLERANCE), ``reference`` ({column: value} of the study's
    reference_values, NaN where a column lacks the quantity) and a ``note`` on a
    tensile strength from a disc that broke at a platen."""
    references = result.get("reference_values") or {}
    rows = []
    for q, prop in PROPERTIES.items():
        lab, model = result["lab"][q], result["model"][q]
        error = 100.0 * (model - lab) / lab
        rows.append(dict(quantity=q, units=prop.units, lab=lab, model=model, error_pct=error,
                         missed=not abs(error) <= 100.0 * TOLERANCE,
                         reference={c: v.get(q, math.nan) for c, v in references.items()}))
        if q == "tensile_strength" and result["model"].get("brazilian_platen_failures"):
            rows[-1]["note"] = PLATEN_NOTE
    return rows


def misfits(result):
    """{quantity: error_pct} of the quantities the calibration missed (the
    table's ``missed``), in the table's order; empty when it fits."""
    return {r["quantity"]: round(r["error_pct"], 2) for r in calibration_table(result)
            if r["missed"]}


def misfit_list(missed):
    """``misfits`` as the messages and reports spell them: "ucs -24.6 %, ..."."""
    return ", ".join(f"{q} {e:+.1f} %" for q, e in missed.items())


def accepted_misfit_text(missed, resolution):
    """The warning every loop output carries when it went on with a calibration
    that missed the lab (``--accept-misfit``), or "" when none was missed."""
    if not missed:
        return ""
    return (f"the '{resolution}' calibration missed the lab (accepted with --accept-misfit): "
            f"{misfit_list(missed)}; part of every misfit the loop reports is the "
            "calibration's own")


def misfit_text(result):
    """One line naming what a calibration missed, or "" when it fits."""
    missed = misfits(result)
    if not missed:
        return ""
    return (f"the '{result['resolution']}' calibration missed the lab by more than "
            f"{100 * TOLERANCE:g} %: {misfit_list(missed)} (at this resolution the model "
            "cannot represent the rock's lab values; docs/modelling.md, Calibration)")


def error_text(row):
    """A held-out row's error against the lab: "ucs +8.9 +- 2.1 %"."""
    return f"{row['quantity']} {row['error_pct']:+.1f} +- {row['error_se_pct']:.1f} %"


def holdout_misses_text(hold):
    """One line naming what a held-out check (a calibration's ``holdout``)
    found beyond the tolerance by more than its scatter, or ""."""
    missed = [r for r in (hold or {}).get("rows", ()) if r["status"] == "misses"]
    if not missed:
        return ""
    need = max(r["packings_needed"] for r in missed)
    return (f"the calibration does not hold on {hold['packings']} packings it was not fitted "
            f"on: {', '.join(map(error_text, missed))}; its packings' mean fitted their own "
            f"scatter along with the rock (a mean has a standard error of {50 * TOLERANCE:g} "
            f"% on about {need} packings: the study's calibration packings / "
            "brazilian_packings)")


def _table_csv(result):
    columns = list(result.get("reference_values") or {})
    lines = [",".join(["quantity", "lab", *columns, "model", "error_pct"])]
    for r in calibration_table(result):
        lines.append(",".join([f"{r['quantity']}_{r['units'].lower()}", f"{r['lab']:.4g}",
                               *(f"{r['reference'][c]:.4g}" for c in columns),
                               f"{r['model']:.4g}", f"{r['error_pct']:.2f}"]))
    return "\n".join(lines) + "\n"


def save(result, folder):
    """calibration_<resolution>.json (knobs, material, history) and .csv (the
    Table 4 layout) in ``folder``; calibration.csv is the table of the finest
    resolution calibrated so far. Returns the json path."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    json_path = saved_path(folder, result["resolution"])
    json_path.write_text(json.dumps(result, indent=1, sort_keys=True, default=json_default))
    json_path.with_suffix(".csv").write_text(_table_csv(result))
    for res in finest_first():
        path = saved_path(folder, res)
        if path.is_file():
            finest = json.loads(path.read_text())
            finest["reference_values"] = result.get("reference_values")
            (folder / "calibration.csv").write_text(_table_csv(finest))
            break
    return json_path


def calibration_key(study):
    """What fixes a calibration's outcome: the starting material, the lab file's
    contents, the specimen and loading settings, the resolution, the stages, the
    model version and the versions of the effects switched on (not the code
    digest: a refactor must not force a recalibration; a physics change bumps
    MODEL_VERSION or the effect's version)."""
    cal = study.calibration
    inputs = dict(
        material=study.material, lab=Path(cal["measurements"]).read_text(),
        angle=cal["angle_deg"], packings=cal["packings"], start=cal.get("start"),
        resolution=study.resolution,
        radii=study.radii_mm, mica=study.mica_thickness_mm,
        quartz=study.quartz_thickness_mm, speed=study.platen_speed, seed=study.seed,
        stages=study_stages(study.material), model=MODEL_VERSION,
        boundary=study.lateral_boundary)
    if study.effects:
        inputs["effects"] = study.effects
        revised = {name: get(name).version for name in study.effects if get(name).version > 1}
        if revised:
            inputs["effect_versions"] = revised
    if study.brazilian_jaws != "flat":
        inputs["jaws"] = study.brazilian_jaws
    if study.packing_layout != "shared":
        inputs["packing_layout"] = study.packing_layout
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
    # the study's reference columns are shown beside any calibration of it: they
    # do not change its outcome, so they are not part of its key
    references = study.calibration.get("reference_values") or {}
    if not force:
        saved = load_saved(study, folder)
        if saved is not None:
            log(f"calibration: using {saved_path(folder, study.resolution)}")
            _warn_misfit(saved, log)
            return dict(saved, reference_values=references)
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
    result["reference_values"] = references
    save(result, folder)
    _warn_misfit(result, log)
    return result


def _warn_misfit(result, log):
    for text in (misfit_text(result), holdout_misses_text(result.get("holdout"))):
        if text:
            log("WARNING " + text)
