"""The study Dataset: one xarray Dataset per study, CF-style attributes, netCDF4.

Dims: angle [degree], confinement [MPa] (0 = UCS), packing, plus crack_kind and
record (stress-strain samples). Every data variable has ``units`` (UDUNITS
spellings, as CF asks) and ``long_name``. ``tensile_strength`` is NaN where the
ISRM method rejects the disc (it broke at a platen, not by a central split);
``tensile_strength_all`` keeps every disc's peak.
"""
from datetime import datetime, timezone
import json
import os
from pathlib import Path
import subprocess

import numpy as np
import xarray as xr

from dem_core import MODEL_VERSION, __version__ as ENGINE_VERSION
from pipeline import __version__ as PIPELINE_VERSION
from pipeline.spec.envelope import mohr_coulomb
from pipeline.run.digests import code_digest
from pipeline.spec.quantities import QUANTITIES, RECORD_KEYS, cf_units
from pipeline.spec.resolution import resolution as get_resolution

CRACK_KINDS = tuple(f"{m}_{f}" for m in ("tension", "shear")
                    for f in ("mica_mica", "quartz_quartz", "mica_quartz"))
CURVE_POINTS = 400
COMPRESSION_QUANTITIES = ("peak_stress", "youngs_modulus", "poisson_ratio",
                          "crack_initiation_stress", "crack_damage_stress")
STATUS = {"ok": 0, "failed": 1, "missing": 2}


def _declared(*names):
    return {n: (cf_units(QUANTITIES[n].units), QUANTITIES[n].long_name) for n in names}


COMPRESSION = dict(
    **_declared(*COMPRESSION_QUANTITIES),
    confinement_error=("1", "largest relative deviation of sigma_3 from target up to peak"),
    steps=("1", "loading steps"),
    wall_time=("s", "wall time of the virtual test"),
    n_particles=("1", "discs in the specimen"),
    status=("1", "0 ok, 1 failed, 2 missing"),
)
BRAZILIAN = dict(
    **_declared("tensile_strength"),
    tensile_strength_all=("MPa", "Brazilian peak stress 2F/(pi D t) of every disc, those "
                          "that broke at a platen included"),
    brazilian_steps=("1", "loading steps of the Brazilian test"),
    brazilian_central_cracks=("1", "cracks within D/4 of the disc centre at the peak load "
                              "(0: the disc broke from a platen contact, not by a "
                              "central split)"),
    brazilian_status=("1", "0 ok, 1 failed, 2 missing"),
)


def _git_commit():
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                              cwd=Path(__file__).parent, timeout=10).stdout.strip() or "unknown"
    except Exception:
        return "unknown"


def _resample(values, n=CURVE_POINTS):
    """At most n samples of a curve, always keeping its peak."""
    values = np.asarray(values, float)
    if len(values) <= n:
        return np.arange(len(values))
    idx = np.linspace(0, len(values) - 1, n - 1).astype(int)
    return np.unique(np.append(idx, int(np.argmax(values))))


def build_dataset(study, entries):
    """``entries``: list of (spec dict, payload) for every task of the study."""
    angles = np.array(study.angles_deg, float)
    conf = np.array(study.confinements_mpa, float)
    packs = np.arange(study.packings)
    shape3 = (len(angles), len(conf), len(packs))
    shape2 = (len(angles), len(packs))
    v3 = {k: np.full(shape3, np.nan) for k in COMPRESSION}
    v3["status"] = np.full(shape3, STATUS["missing"], np.int8)
    v2 = {k: np.full(shape2, np.nan) for k in BRAZILIAN}
    v2["brazilian_status"] = np.full(shape2, STATUS["missing"], np.int8)
    cracks3 = np.zeros(shape3 + (len(CRACK_KINDS),), np.int32)
    cracks2 = np.zeros(shape2 + (len(CRACK_KINDS),), np.int32)
    curves3 = {k: np.full(shape3 + (CURVE_POINTS,), np.nan)
               for k in ("axial_strain", "axial_stress", "lateral_strain")}
    curves2 = {k: np.full(shape2 + (CURVE_POINTS,), np.nan)
               for k in ("axial_strain", "axial_stress")}
    failures = []
    pictures = {}
    for spec, payload in entries:
        a = int(np.flatnonzero(angles == spec["angle_deg"])[0])
        p = spec["packing"]
        ok = payload is not None and payload["status"] == "ok"
        if payload is not None and not ok:
            failures.append(dict(test=spec["test"], angle_deg=spec["angle_deg"],
                                 confinement_mpa=spec["confinement_mpa"], packing=p,
                                 reason=payload["reason"]))
        status = STATUS["missing"] if payload is None else STATUS["ok" if ok else "failed"]
        rec = payload["record"] if ok else None
        arr = payload["arrays"] if ok else None
        if spec["test"] == "brazilian":
            v2["brazilian_status"][a, p] = status
            if ok:
                peak = rec[RECORD_KEYS["tensile_strength"]]
                central = rec["central_cracks_at_peak"]
                v2["tensile_strength_all"][a, p] = peak
                v2["tensile_strength"][a, p] = peak if central else np.nan
                v2["brazilian_steps"][a, p] = rec["steps"]
                v2["brazilian_central_cracks"][a, p] = central
                cracks2[a, p] = [rec["cracks"][k] for k in CRACK_KINDS]
                idx = _resample(arr["curve_axial_stress"])
                curves2["axial_strain"][a, p, :len(idx)] = arr["curve_axial_strain"][idx]
                curves2["axial_stress"][a, p, :len(idx)] = arr["curve_axial_stress"][idx] / 1e6
            continue
        c = int(np.flatnonzero(conf == spec["confinement_mpa"])[0])
        if ok and spec["test"] == "ucs" and p == 0:
            pictures[a] = arr
        v3["status"][a, c, p] = status
        if not ok:
            continue
        for q in COMPRESSION_QUANTITIES:
            v3[q][a, c, p] = rec[RECORD_KEYS[q]]
        v3["confinement_error"][a, c, p] = rec.get("confinement_error_to_peak", 0.0)
        v3["steps"][a, c, p] = rec["steps"]
        v3["wall_time"][a, c, p] = rec["wall_time_s"]
        v3["n_particles"][a, c, p] = rec["n_particles"]
        cracks3[a, c, p] = [rec["cracks"][k] for k in CRACK_KINDS]
        idx = _resample(arr["curve_axial_stress"])
        for k in curves3:
            scale = 1e-6 if k == "axial_stress" else 1.0
            curves3[k][a, c, p, :len(idx)] = arr[f"curve_{k}"][idx] * scale
    coh, phi = mohr_coulomb_grid(v3["peak_stress"], conf)
    dims3, dims2 = ("angle", "confinement", "packing"), ("angle", "packing")
    data = {}
    for k, (units, name) in COMPRESSION.items():
        data[k] = (dims3, v3[k], dict(units=units, long_name=name))
    for k, (units, name) in BRAZILIAN.items():
        data[k] = (dims2, v2[k], dict(units=units, long_name=name))
    data["tensile_strength"][2].update(
        ancillary_variables="brazilian_central_cracks tensile_strength_all",
        comment="NaN where the disc broke at a platen (brazilian_central_cracks = 0): the "
                "ISRM method rejects such a test")
    for k in ("status", "brazilian_status"):
        data[k][2].update(flag_values=np.array([0, 1, 2], np.int8),
                          flag_meanings="ok failed missing")
    for k, v in (("cohesion", coh), ("friction_angle", phi)):
        data[k] = (dims2, v, dict(units=cf_units(QUANTITIES[k].units),
                                  long_name=QUANTITIES[k].long_name))
    data["crack_count"] = (dims3 + ("crack_kind",), cracks3,
                           dict(units="1", long_name="micro-cracks by mode and contact family"))
    data["brazilian_crack_count"] = (dims2 + ("crack_kind",), cracks2,
                                     dict(units="1", long_name="Brazilian micro-cracks by "
                                          "mode and contact family"))
    labels = dict(axial_strain=("1", "axial strain (compression positive)"),
                  axial_stress=("MPa", "axial stress (compression positive)"),
                  lateral_strain=("1", "lateral strain on the specimen sides "
                                  "(compression positive)"))
    for k, arrk in curves3.items():
        data[f"curve_{k}"] = (dims3 + ("record",), arrk,
                              dict(units=labels[k][0], long_name=labels[k][1]))
    for k, arrk in curves2.items():
        data[f"brazilian_curve_{k}"] = (dims2 + ("record",), arrk,
                                        dict(units=labels[k][0], long_name="Brazilian "
                                             + (labels[k][1] if k != "axial_stress" else
                                                "stress 2F/(pi D t)")))
    data.update(_failure_pictures(pictures, len(angles)))
    ds = xr.Dataset(data, coords=dict(
        angle=("angle", angles, dict(units="degree", long_name="layering angle: dip of the "
                                     "layers from the horizontal, load vertical")),
        confinement=("confinement", conf, dict(units="MPa", long_name="confining stress "
                                               "sigma_3 (0 = UCS)")),
        packing=("packing", packs, dict(units="1", long_name="particle arrangement index")),
        crack_kind=("crack_kind", np.array(CRACK_KINDS), dict(long_name="mode_family")),
        record=("record", np.arange(CURVE_POINTS), dict(units="1",
                                                        long_name="curve sample index"))))
    res = get_resolution(study.resolution)
    ds.attrs.update(
        title=f"layered-rock DEM study {study.name}, {study.resolution} resolution",
        Conventions="CF-1.8",
        institution=study.institution or "unspecified (the study's institution field)",
        source=f"layered-rock-dem {PIPELINE_VERSION}: 2D flat-joint bonded-particle model "
               f"{MODEL_VERSION}, virtual UCS, biaxial and Brazilian tests",
        references=study.references or "none given (the study's references field)",
        history=f"{datetime.now(timezone.utc).isoformat(timespec='seconds')} study "
                f"{study.source and Path(study.source).name or study.name} run at "
                f"'{study.resolution}' resolution",
        package_version=PIPELINE_VERSION, engine_version=ENGINE_VERSION,
        model_version=MODEL_VERSION, code_digest=code_digest(), git_commit=_git_commit(),
        study=study.to_json(), resolution=study.resolution,
        effects=json.dumps(study.effects or {}, sort_keys=True),
        radius_scale=res.radius_scale,
        created=datetime.now(timezone.utc).isoformat(timespec="seconds"),
        angle_convention="dip of the layering from the horizontal; load vertical; "
                         "0 deg = layers perpendicular to the load",
        sign_convention="stresses and strains compression positive",
        bonded_fraction_mode=json.loads(study.to_json())["material"].get(
            "bonded_fraction_mode", "contact"),
        failures=json.dumps(failures), n_failed=len(failures))
    return ds


def _failure_pictures(pictures, n_angles):
    """The final state of each angle's UCS test on packing 0 (discs and cracks,
    padded with nan along ``disc`` and ``crack``), so that the failure modes
    can be drawn from the netCDF alone."""
    if not pictures:
        return {}
    n_disc = max(len(a["final_rad"]) for a in pictures.values())
    n_crack = max(max(len(a["crack_mode"]) for a in pictures.values()), 1)
    disc = {k: np.full((n_angles, n_disc), np.nan) for k in ("x", "y", "r", "mineral")}
    crack = {k: np.full((n_angles, n_crack), np.nan)
             for k in ("x", "y", "length", "orientation", "mode")}
    for a, arr in pictures.items():
        n = len(arr["final_rad"])
        disc["x"][a, :n], disc["y"][a, :n] = arr["final_pos"][:, 0], arr["final_pos"][:, 1]
        disc["r"][a, :n], disc["mineral"][a, :n] = arr["final_rad"], arr["final_label"]
        m = len(arr["crack_mode"])
        for k in crack:
            crack[k][a, :m] = arr[f"crack_{k}"]
    units = dict(x="m", y="m", r="m", mineral="1", length="m", orientation="rad", mode="1")
    names = dict(x="x position", y="y position", r="radius",
                 mineral="mineral (0 mica, 1 quartz)", length="crack length (interface width)",
                 orientation="crack orientation from the x axis",
                 mode="crack mode (1 tension, 2 shear)")
    out = {}
    for k, v in disc.items():
        out[f"failure_disc_{k}"] = (("angle", "disc"), v, dict(
            units=units[k], long_name=f"UCS packing 0 final disc {names[k]}"))
    for k, v in crack.items():
        out[f"failure_crack_{k}"] = (("angle", "crack"), v, dict(
            units=units[k], long_name=f"UCS packing 0 {names[k]}"))
    return out


def mohr_coulomb_grid(peak, conf):
    """Cohesion and friction angle per (angle, packing) from the finite peaks."""
    na, _, npk = peak.shape
    coh = np.full((na, npk), np.nan)
    phi = np.full((na, npk), np.nan)
    for a in range(na):
        for p in range(npk):
            ok = np.isfinite(peak[a, :, p])
            if len(np.unique(conf[ok])) >= 2:
                coh[a, p], phi[a, p], _, _ = mohr_coulomb(conf[ok], peak[a, ok, p])
    return coh, phi


# when they were written, not what: a file that differs only in these is the same study
PROVENANCE = ("created", "history", "git_commit")


def write_netcdf(ds, path):
    """Write atomically (a reader never sees a half-written file), compressed,
    with string labels as CF character arrays. A file that already holds the
    same study (equal but for ``PROVENANCE``) is left as it is, so re-running
    a study does not touch its results. Returns (path, written)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    encoding = {k: dict(zlib=True, complevel=4) for k in ds.data_vars}
    encoding.update({k: dict(dtype="S1") for k, v in ds.variables.items() if v.dtype.kind == "U"})
    ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)
    if path.is_file() and _same_study(tmp, path):
        tmp.unlink()
        return path, False
    os.replace(tmp, path)
    return path, True


def _same_study(new, old):
    try:
        with xr.open_dataset(new) as a, xr.open_dataset(old) as b:
            attrs = [{k: v for k, v in d.attrs.items() if k not in PROVENANCE} for d in (a, b)]
            return (attrs[0].keys() == attrs[1].keys()
                    and all(np.array_equal(v, attrs[1][k]) for k, v in attrs[0].items())
                    and a.drop_attrs(deep=False).identical(b.drop_attrs(deep=False)))
    except (OSError, ValueError):
        return False


def brazilian_peaks(ds):
    """(angle, packing) Brazilian peak stress of every disc, those that broke
    at a platen included: ``tensile_strength_all``, or ``tensile_strength`` in
    a file without it (which then holds every disc)."""
    return ds["tensile_strength_all"] if "tensile_strength_all" in ds else ds.tensile_strength


__all__ = ["build_dataset", "brazilian_peaks", "write_netcdf", "CRACK_KINDS", "STATUS"]
