"""Coarse screening, fine confirmation: rank every candidate at a coarser
resolution, where a virtual test costs a fraction, then diagnose only the
leading ones at the study's resolution, and say whether the ranking held.

A screening is worth only what the two resolutions agree on: each has its
own calibration, and where their models differ beyond the packing scatter
at the measured points, a coarse ranking may not carry over. The comparison
of the two calibrated models is therefore part of every screening result.
"""
import math

import numpy as np

from pipeline.loop.diagnose import diagnose

KEEP = 3                 # candidates confirmed at the study's resolution
DISAGREE_Z = 2.0         # a point where the resolutions' models differ beyond this


def screen_and_confirm(coarse_study, study, measurements, client, cache_dir, candidates=None,
                       keep=KEEP, **options):
    """The diagnosis of ``study`` on the ``keep`` of ``candidates`` (default:
    the library) that lead at the resolution of ``coarse_study`` (both
    calibrated), with ``screening``: the coarse ranking, whether it held and
    how the two models disagree. ``options`` go to both diagnoses
    (pipeline.loop.diagnose.diagnose); what to measure next is planned at the
    study's resolution alone."""
    coarse = diagnose(coarse_study, measurements, client, cache_dir, candidates,
                      **dict(options, plan_runs=False))
    leading = [r["effect"] for r in coarse["ranking"][:keep]]
    fine = diagnose(study, measurements, client, cache_dir, candidates=leading, **options)
    fine["screening"] = screening(coarse, fine, coarse_study.resolution, keep)
    fine["runs_computed"] += coarse["runs_computed"]
    fine["runs_cached"] += coarse["runs_cached"]
    return fine


def screening(coarse, fine, resolution, keep):
    """What the screening found and whether it held (pure: two diagnosis results)."""
    coarse_order = [r["effect"] for r in coarse["ranking"]]
    leading = coarse_order[:keep]
    fine_order = [r["effect"] for r in fine["ranking"]]
    return dict(resolution=resolution, keep=keep, coarse_ranking=coarse_order,
                coarse_verdict=coarse["verdict"]["verdict"],
                fine_verdict=fine["verdict"]["verdict"],
                coarse_runs=coarse["runs_computed"],
                top_held=bool(fine_order) and fine_order[0] == leading[0],
                order_held=fine_order == leading,
                verdict_held=coarse["verdict"]["verdict"] == fine["verdict"]["verdict"],
                disagreement=model_disagreement(coarse["points"], fine["points"],
                                                fine["sigma"]))


def model_disagreement(coarse_points, fine_points, fine_sigma):
    """The two calibrated models at the points both compared: each point's
    difference in units of the fine diagnosis' sigma (``fine_sigma``, one per
    fine point), the relative difference, and how many differ beyond
    DISAGREE_Z. ``agree`` is None when no point could be compared (none in
    common, or no sigma): then nothing is known either way."""
    def key(p):
        return p["test"], p["angle_deg"], p["confinement_mpa"], p["quantity"]
    coarse = {key(p): p for p in coarse_points}
    rows = []
    for p, sigma in zip(fine_points, fine_sigma):
        c = coarse.get(key(p))
        if c is None:
            continue
        z = (c["model"] - p["model"]) / sigma if sigma > 0 else math.nan
        rows.append(dict(test=p["test"], angle_deg=p["angle_deg"],
                         confinement_mpa=p["confinement_mpa"], quantity=p["quantity"],
                         coarse=c["model"], fine=p["model"], z=z,
                         rel=(c["model"] - p["model"]) / p["model"]))
    zs = np.array([r["z"] for r in rows if math.isfinite(r["z"])])
    return dict(points=rows, compared=len(rows),
                beyond=int((np.abs(zs) > DISAGREE_Z).sum()),
                rms_z=float(np.sqrt(np.mean(zs ** 2))) if len(zs) else math.nan,
                agree=bool(not (np.abs(zs) > DISAGREE_Z).any()) if len(zs) else None)
