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
from pipeline.compare import FAIL_Z, measurement_std, pooled_scatter
from pipeline.diagnose import projector, rank
from pipeline.measurements import UNITS
from pipeline.scheduler import run_cached
from pipeline.tasks import make_task, task_id

LOG_STEP = 0.1           # calibration knob step for the sensitivities (10 %)
# what a diagnosis lets re-adjust by default: the calibration's knobs and the
# bond friction angle, which tilts the envelope where it is not saturated
REFIT_KNOBS = ("emod_scale", "strength_scale", "friction_scale", "friction_angle_scale",
               "cohesion_scale")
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
    return p, p.off + 0.5 * (far - p.off)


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
                out[(test, angle, conf, k)] = make_task(s.spec(test, angle, conf, k),
                                                        material, effects)
        return out

    def evaluate(self, variants):
        """{label: (material, effects)} -> {label: (mean (n,), packing std (n,),
        NaN with fewer than two packings)}, all variants submitted as one batch."""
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
                std.append(ok.std(ddof=1) if len(ok) > 1 else math.nan)
            out[label] = (np.array(mean), np.array(std))
        return out


def diagnose(study, measurements, client, cache_dir, candidates=None, knobs=None,
             default_rel_std=0.05):
    """Rank the candidate effects (default: the whole library) as explanations
    of the misfit between the study's model and the measurements, with the
    calibration knobs (default: REFIT_KNOBS) allowed to
    re-adjust. Returns a dict: verdict, ranking rows, the runs made."""
    rows = direct_rows(measurements)
    if not rows:
        raise ValueError("the measurements have no ucs, triaxial or brazilian rows to "
                         "diagnose (envelope rows are fits of the peak stresses)")
    knobs = knobs or list(REFIT_KNOBS)
    names = candidates or list(EFFECTS)
    effects = {n: get(n) for n in names}
    base_effects = dict(study.effects or {})
    pm = PointModel(study, rows, client, cache_dir)
    variants = {"base": (study.material, base_effects)}
    for k in knobs:
        variants[f"knob:{k}"] = (scaled_material(study.material,
                                                 {k: math.exp(LOG_STEP)}), base_effects)
    trials = {n: trial_value(e) for n, e in effects.items()}
    for n, (p, value) in trials.items():
        variants[f"effect:{n}"] = (study.material, dict(base_effects, **{n: {p.name: value}}))
    out = pm.evaluate(variants)
    base, scatter = out["base"]
    scatter = pooled_scatter([(m.test, m.quantity) for m in rows], base, scatter)
    measured = np.array([m.value for m in rows])
    meas_std = np.array([measurement_std(m, default_rel_std) for m in rows])
    sigma = np.hypot(meas_std, scatter)
    cal = np.column_stack([(out[f"knob:{k}"][0] - base) / LOG_STEP for k in knobs])
    sens = {n: (out[f"effect:{n}"][0] - base) / (value - p.off)
            for n, (p, value) in trials.items()}
    bounds = {n: (p.lo - p.off, p.hi - p.off) for n, (p, _) in trials.items()}
    verdict, ranking = rank(base - measured, sigma, cal, sens, bounds)
    for r in ranking:
        p = trials[r["effect"]][0]
        r["parameter"] = p.name
        r["implied_value"] = p.off + r["implied_change"] if math.isfinite(
            r["implied_change"]) else math.nan
    points = [dict(test=m.test, angle_deg=m.angle_deg, confinement_mpa=m.confinement_mpa,
                   quantity=m.quantity, units=UNITS[m.quantity], measured=m.value,
                   model=float(b), rel_error=float((b - m.value) / m.value),
                   z=float((b - m.value) / sg), fails=bool(abs((b - m.value) / sg) > FAIL_Z))
              for m, b, sg in zip(rows, base, sigma)]
    return dict(verdict=verdict, ranking=ranking, knobs=knobs,
                trials={n: (p.name, value) for n, (p, value) in trials.items()},
                runs_computed=pm.computed, points=points,
                residual=(base - measured).tolist(), sigma=sigma.tolist(),
                knob_sensitivity=[cal[:, i].tolist() for i in range(cal.shape[1])],
                effect_sensitivity={n: v.tolist() for n, v in sens.items()})


def write_report(result, folder, measurements_name, study):
    """diagnosis/report.md with its figure and ranking.csv; returns the paths."""
    from pathlib import Path
    from pipeline.compare import where_it_fails_figure
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    fig = where_it_fails_figure(result["points"], folder / "where_it_fails.png",
                                title="calibrated model - measurement")
    cols = ("effect", "parameter", "score", "p_value", "implied_value", "implied_se",
            "explained_share", "aliasing", "verdict")
    table = folder / "ranking.csv"
    table.write_text("\n".join([",".join(cols)] + [",".join(
        f"{r[c]:.4g}" if isinstance(r[c], float) else str(r[c]) for c in cols)
        for r in result["ranking"]]) + "\n")
    v = result["verdict"]
    failing = [p for p in result["points"] if p["fails"]]
    lines = [f"# Diagnosis of {study.name} against {measurements_name}", "",
             f"Model: {study.resolution} resolution, {study.packings} packing(s), "
             f"calibration knobs free: {', '.join(result['knobs'])}.",
             f"Compared: {len(result['points'])} measured points; {len(failing)} fail "
             f"(|z| > {FAIL_Z:g}).", "",
             f"**Verdict: {v['verdict']}** (lack of fit after re-calibration: chi-square "
             f"{v['misfit']:.1f} on {v['dof']} degrees of freedom, p = {v['p_lack_of_fit']:.2g})",
             "", "## Where the model fails", "", "![where it fails](where_it_fails.png)", "",
             "## Candidate effects, best first", "",
             "| effect | parameter | score | p | implied value +- s.e. | share explained "
             "| aliasing | verdict |", "|---|---|---|---|---|---|---|---|"]
    for r in result["ranking"]:
        lines.append(f"| {r['effect']} | {r['parameter']} | {r['score']:.1f} | "
                     f"{r['p_value']:.2g} | {r['implied_value']:.3g} +- {r['implied_se']:.2g} | "
                     f"{100 * r['explained_share']:.0f} % | {r['aliasing']:.2f} | "
                     f"{r['verdict']} |")
    lines += ["", "s.e.: the standard error of the implied value with the knobs free; "
              "an effect whose s.e. is comparable to its range cannot be pinned down by "
              "these measurements, whatever its score.", "",
              f"{result['runs_computed']} virtual tests run for this diagnosis (the rest "
              "came from the task cache)."]
    report = folder / "report.md"
    report.write_text("\n".join(lines) + "\n")
    return dict(report=str(report), figure=str(fig), table=str(table))


def improve(study, measurements, effect, client, cache_dir, knobs=None, diagnosis=None,
            max_evals=6, default_rel_std=0.05):
    """Switch ``effect`` on, fit its first parameter together with the
    calibration knobs to the measurements (weighted least squares, scipy,
    starting from the diagnosis' implied value and reusing its sensitivities
    as the Jacobian), re-run, and return the points before and after with the
    weighted RMSE of each."""
    from scipy import optimize
    rows = direct_rows(measurements)
    e = get(effect)
    p = e.parameters[0]
    knobs = knobs or list(REFIT_KNOBS)
    diagnosis = diagnosis or diagnose(study, measurements, client, cache_dir, [effect],
                                      knobs, default_rel_std)
    row = next(r for r in diagnosis["ranking"] if r["effect"] == effect)
    start = row["implied_value"] if math.isfinite(row["implied_value"]) else \
        trial_value(e)[1]
    start = min(max(start, p.lo), p.hi)
    pm = PointModel(study, rows, client, cache_dir)
    measured = np.array([m.value for m in rows])
    sigma = np.array(diagnosis["sigma"])
    base_effects = dict(study.effects or {})

    def variant(x):
        value = float(np.clip(x[0], p.lo, p.hi))
        material = scaled_material(study.material, {k: math.exp(v) for k, v in
                                                    zip(knobs, x[1:])})
        return material, dict(base_effects, **{effect: {p.name: value}})

    seen = {}

    def fun(x):
        key = tuple(np.round(x, 12))
        if key not in seen:
            mean, _ = pm.evaluate({"x": variant(x)})["x"]
            seen[key] = (x.copy(), (mean - measured) / sigma)
        return seen[key][1]

    jac = np.column_stack([np.array(diagnosis["effect_sensitivity"][effect])]
                          + [np.array(c) for c in diagnosis["knob_sensitivity"]]) / sigma[:, None]
    x0 = np.concatenate([[start], np.zeros(len(knobs))])
    lo = np.concatenate([[p.lo], [math.log(KNOBS[k].lo) for k in knobs]])
    hi = np.concatenate([[p.hi], [math.log(KNOBS[k].hi) for k in knobs]])
    optimize.least_squares(fun, np.clip(x0, lo, hi), jac=lambda x: jac, bounds=(lo, hi),
                           max_nfev=max_evals, xtol=1e-3, ftol=1e-3)
    best_x, best_r = min(seen.values(), key=lambda v: float(v[1] @ v[1]))
    before = np.array(diagnosis["residual"]) / sigma
    # standard error of the fitted value with the knobs free: one over the
    # part of its weighted signature that the knobs cannot mimic
    own = np.linalg.norm(projector(jac[:, 1:]) @ jac[:, 0])
    return dict(effect=effect, parameter=p.name, value=float(np.clip(best_x[0], p.lo, p.hi)),
                value_se=float(1.0 / own) if own > 0 else math.inf,
                knobs={k: math.exp(v) for k, v in zip(knobs, best_x[1:])},
                weighted_rmse_before=float(np.sqrt(np.mean(before ** 2))),
                weighted_rmse_after=float(np.sqrt(np.mean(best_r ** 2))),
                points_before=diagnosis["points"],
                rel_error_after=(best_r * sigma / measured).tolist(),
                z_after=best_r.tolist(),
                evaluations=len(seen), runs_computed=pm.computed)


def error_fall_figure(before, after, path, effect):
    """Per quantity, the relative error over angle before and after the effect
    was added (one line per confinement)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    groups = {}
    for b, a in zip(before, after):
        groups.setdefault((b["test"], b["quantity"]), []).append((b, a))
    fig, axes = plt.subplots(1, len(groups), figsize=(3.3 * len(groups), 3.2), squeeze=False)
    for ax, ((test, q), pairs) in zip(axes[0], groups.items()):
        for conf in sorted({b["confinement_mpa"] for b, _ in pairs}, key=str):
            sel = sorted([(b, a) for b, a in pairs if str(b["confinement_mpa"]) == str(conf)],
                         key=lambda ba: ba[0]["angle_deg"])
            x = [b["angle_deg"] for b, _ in sel]
            label = "" if math.isnan(conf) or test != "triaxial" else f", {conf:g} MPa"
            ax.plot(x, [100 * b["rel_error"] for b, _ in sel], "o--", color="tab:red",
                    label="before" + label, alpha=0.8)
            ax.plot(x, [100 * a["rel_error"] for _, a in sel], "s-", color="tab:blue",
                    label=f"with {effect}" + label)
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xlabel("layering angle [deg]")
        ax.set_title(f"{test} {q} [{pairs[0][0]['units']}]", fontsize=8)
    axes[0][0].set_ylabel("model - measured [%]")
    axes[0][0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path


def write_improve_report(res, folder):
    """improve.csv, before/after maps, the error-fall figure, and a section
    "What was added" appended to the folder's report.md. Returns the paths."""
    from pathlib import Path
    from pipeline.compare import where_it_fails_figure
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    before = res["points_before"]
    after = [dict(p, rel_error=e, z=z, fails=abs(z) > FAIL_Z)
             for p, e, z in zip(before, res["rel_error_after"], res["z_after"])]
    effect = res["effect"]
    figs = [str(where_it_fails_figure(before, folder / "before.png", title="before")),
            str(where_it_fails_figure(after, folder / "after.png",
                                      title=f"after adding {effect}")),
            str(error_fall_figure(before, after, folder / "error_fall.png", effect))]
    table = folder / "improve.csv"
    table.write_text("test,angle_deg,confinement_mpa,quantity,units,measured,"
                     "rel_error_before,rel_error_after,z_before,z_after\n" + "".join(
                         f"{b['test']},{b['angle_deg']:g},{b['confinement_mpa']:g},"
                         f"{b['quantity']},{b['units']},{b['measured']:.6g},"
                         f"{b['rel_error']:.4f},{a['rel_error']:.4f},{b['z']:.3f},{a['z']:.3f}\n"
                         for b, a in zip(before, after)))
    lines = ["", f"## What was added: {effect}", "",
             f"{effect} switched on and fitted with the calibration knobs: {res['parameter']} "
             f"= {res['value']:.3g} +- {res['value_se']:.2g} (standard error); knobs " + ", ".join(f"{k} x{v:.3g}" for k, v in
                                                         res["knobs"].items()) + ".",
             f"Weighted RMSE (root mean square of z): {res['weighted_rmse_before']:.2f} -> "
             f"{res['weighted_rmse_after']:.2f}; failing points "
             f"{sum(p['fails'] for p in before)} -> {sum(p['fails'] for p in after)} "
             f"({res['evaluations']} evaluations, {res['runs_computed']} virtual tests run).",
             "", "![error fall](error_fall.png)", "", "![before](before.png) "
             "![after](after.png)", "",
             "| test | angle [deg] | confinement [MPa] | quantity | error before | error after |",
             "|---|---|---|---|---|---|"]
    for b, a in zip(before, after):
        conf = "-" if math.isnan(b["confinement_mpa"]) else f"{b['confinement_mpa']:g}"
        lines.append(f"| {b['test']} | {b['angle_deg']:g} | {conf} | {b['quantity']} | "
                     f"{100 * b['rel_error']:+.1f} % | {100 * a['rel_error']:+.1f} % |")
    report = folder / "report.md"
    text = report.read_text() if report.is_file() else ""
    marker = "\n## What was added"
    if marker in text:          # a re-run of improve replaces its section
        text = text[:text.index(marker)]
    report.write_text(text.rstrip("\n") + "\n" + "\n".join(lines) + "\n")
    return dict(report=str(report), table=str(table), figures=figs)
