"""Model versus measurement: residuals, z-scores, error metrics and a picture of
where the model fails.

The model value at a measured point is the packing mean; a residual's
uncertainty combines that mean's and the measured value's, each counted once
(pipeline.loop.noise).
"""
import math

import numpy as np

from pipeline.loop.noise import residual_sigma
from pipeline.run.dataset import brazilian_peaks
from pipeline.spec.points import SLENDERNESS

FAIL_Z = 2.0        # |z| above this marks a failing point


def _model_values(ds, m):
    """Packing values of the model at one measurement, or ValueError naming the
    file line when the dataset does not hold that point."""
    where = f"measurement line {m.line} ({m.test}, {m.angle_deg:g} deg, {m.quantity})"
    hint = ("; diagnose and improve run the model at the measured points whatever the "
            "study's grid, or add the point to the study and run it")
    if m.slenderness != SLENDERNESS:
        raise ValueError(f"{where}: the model's results have specimens of slenderness "
                         f"{SLENDERNESS:g} only, the measurement {m.slenderness:g}; "
                         "diagnose and improve run the model at the measured points, "
                         "specimen shape too")
    if m.angle_deg not in ds.angle.values:
        raise ValueError(f"{where}: the model has no {m.angle_deg:g} deg angle (it has "
                         f"{', '.join(f'{a:g}' for a in ds.angle.values)}){hint}")
    if m.test in ("ucs", "triaxial"):
        if m.confinement_mpa not in ds.confinement.values:
            raise ValueError(f"{where}: the model has no confinement {m.confinement_mpa:g} "
                             "MPa (it has "
                             f"{', '.join(f'{c:g}' for c in ds.confinement.values)}){hint}")
        da = ds[m.quantity].sel(angle=m.angle_deg, confinement=m.confinement_mpa)
    elif m.test == "brazilian":
        # every disc counts, those that broke at a platen too, as in the
        # synthesized measurements the loop is proven on
        da = brazilian_peaks(ds).sel(angle=m.angle_deg)
    else:
        da = ds[m.quantity].sel(angle=m.angle_deg)
    return np.asarray(da.values, float)


def compare(ds, measurements, default_rel_std=0.05):
    """One row per measurement: measured, model mean and (pooled) packing std,
    residual (model - measured), relative error, the std of the residual
    (pipeline.loop.noise), z and a fail flag."""
    values = []
    for m in measurements:
        v = _model_values(ds, m)
        values.append(v[np.isfinite(v)])
    means = [float(ok.mean()) if len(ok) else math.nan for ok in values]
    stds = [float(ok.std(ddof=1)) if len(ok) > 1 else math.nan for ok in values]
    noise = residual_sigma([(m.test, m.quantity) for m in measurements], means, stds,
                           [len(ok) for ok in values], [m.value for m in measurements],
                           [m.std for m in measurements], [m.n for m in measurements],
                           [m.scatter for m in measurements], default_rel_std)
    rows = []
    for i, (m, ok, model) in enumerate(zip(measurements, values, means)):
        sigma = float(noise.sigma[i])
        residual = model - m.value
        z = residual / sigma if sigma > 0 else math.nan
        rows.append(dict(test=m.test, angle_deg=m.angle_deg,
                         confinement_mpa=m.confinement_mpa, quantity=m.quantity,
                         units=m.units, measured=m.value, measured_std=float(noise.measured[i]),
                         specimens=m.n, specimen_scatter=m.scatter,
                         model=model, packing_std=float(noise.packing_scatter[i]),
                         model_std=float(noise.model[i]), packings=len(ok),
                         residual=residual, rel_error=residual / m.value, sigma=sigma, z=z,
                         fails=bool(abs(z) > FAIL_Z) if math.isfinite(z) else True,
                         line=m.line))
    return rows


def _summary(rows):
    z = np.array([r["z"] for r in rows], float)
    rel = np.array([r["rel_error"] for r in rows], float)
    return dict(points=len(rows), failing=int(sum(r["fails"] for r in rows)),
                rms_rel_error=float(np.sqrt(np.nanmean(rel ** 2))),
                mean_rel_error=float(np.nanmean(rel)),
                weighted_rmse=float(np.sqrt(np.nanmean(z ** 2))),
                max_abs_z=float(np.nanmax(np.abs(z))) if np.isfinite(z).any() else math.nan,
                **_scatters(rows))


def _scatters(rows):
    """Specimen-to-specimen scatter of the replicated points against the
    model's packing scatter at the same points, both as RMS relative std:
    strength scatter shows here, not in the means. Empty without replicates
    (and for rows that do not say, as the diagnosis' points)."""
    rep = [r for r in rows if r.get("specimens", 1) > 1
           and math.isfinite(r["specimen_scatter"])]
    if not rep:
        return {}
    return dict(replicated_points=len(rep),
                specimen_scatter_rel=float(np.sqrt(np.mean(
                    [(r["specimen_scatter"] / r["measured"]) ** 2 for r in rep]))),
                packing_scatter_rel=float(np.sqrt(np.mean(
                    [(r["packing_std"] / r["model"]) ** 2 for r in rep]))))


def metrics(rows):
    """Error metrics overall and per quantity, per angle and per confinement.
    ``weighted_rmse`` is the root mean square of z (1 = misfit at the noise
    level)."""
    out = {"overall": _summary(rows)}
    for key, name in (("quantity", "per_quantity"), ("angle_deg", "per_angle"),
                      ("confinement_mpa", "per_confinement")):
        groups = {}
        for r in rows:
            k = r[key]
            if isinstance(k, float) and math.isnan(k):
                continue
            groups.setdefault(k, []).append(r)
        out[name] = {(f"{k:g}" if isinstance(k, float) else k): _summary(g)
                     for k, g in sorted(groups.items())}
    return out
