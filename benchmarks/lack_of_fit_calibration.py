"""How calibrated the diagnosis' lack-of-fit test is, on simulated lab sets with
nothing missing: the rock is the model's ensemble, the model and the rock
each sample their own specimens (16 points of four kinds, 3 packings, 3
specimens, 6 % scatter, 3 % measurement noise, 5 knobs, four of them
shifting one kind of point each). The model's packing
errors correlate by --rho between the points of a kind, as its packings are
the same at every angle; a lab's specimens are independent. The same sets
are tested several ways: the diagnosis' rule (sigmas counted once, the
model's correlation estimated and whitened, null distribution simulated),
the same with the points weighted as independent, F on Satterthwaite's
degrees of freedom, chi-square with the same sigmas, and the rule before
(packing scatter whole, the specimens' own stds added to their scatter);
beside them the test of the scatter between
specimens (pipeline.loop.scatter) and the diagnosis' decision, either test
at half the level. A calibrated test has uniform p: a Kolmogorov-Smirnov p
well above 0.05 and 1 % of p below 1 %. With --scatter-factor F the rock's
specimens scatter F times as much as the model's packings (an effect the
model lacks that changes the scatter, more with F > 1, less with F < 1),
and the share of p below a level is the power.

With --model-draws K the model's packings are drawn K times, each draw
shared by an equal share of the sets, as a proof whose noise seeds all
meet one model would (K = 1): a p-value is conditional on the model's draw,
so p over sets that share one is not uniform even for a calibrated test.

--layout per_point gives the model packings of its own at every point, as the
loop's default does: no shared packing error, and no correlation estimated.
--scatter quick replaces the 6 % Gaussian scatter by each kind's scatter and
skewness as the quick resolution's specimens show them (the null proof's 60
specimens per angle): UCS peak 10 %, E 5 %, biaxial peak 7 %, Brazilian 47 %
with skewness 1.2, drawn from gamma distributions of that skewness.

Usage: python benchmarks/lack_of_fit_calibration.py [--sets 1000] [--seed 7] [--rho 0.7]
       [--scatter-factor 1] [--model-draws K] [--layout shared|per_point]
       [--scatter gaussian|quick]
"""
import argparse
from dataclasses import replace

import numpy as np
from scipy import stats

from pipeline.loop.noise import packing_correlation, pooled, residual_sigma
from pipeline.loop.ranking import ALPHA, lack_of_fit, projector, tail
from pipeline.loop.scatter import scatter_test

KINDS = [("ucs", "peak_stress"), ("ucs", "youngs_modulus"), ("triaxial", "peak_stress"),
         ("brazilian", "tensile_strength")]
VALUES = [80.0, 35.0, 120.0, 8.0]
# (relative scatter, skewness) of each kind, from the quick null proof's specimens
SCATTERS = {"gaussian": [(0.06, 0.0)] * len(KINDS),
            "quick": [(0.10, 0.0), (0.05, 0.0), (0.07, 0.35), (0.47, 1.2)]}


def deviates(rng, shape, skews):
    """Standardised deviates (zero mean, unit variance), row i with skewness
    ``skews[i]``: gamma distributed where it is positive, else Gaussian."""
    if not any(skews):
        return rng.standard_normal(shape)
    out = np.empty(shape)
    for i, g in enumerate(skews):
        if g > 0:
            k = 4.0 / g ** 2
            out[i] = (rng.gamma(k, size=shape[1]) - k) / np.sqrt(k)
        else:
            out[i] = rng.standard_normal(shape[1])
    return out


def one_set(rng, knobs, rho, packings=3, specimens=3, scatter="gaussian", noise=0.03,
            factor=1.0, model_rng=None, per_point=False):
    """{rule: p} of one simulated lab set; the model's packings drawn from
    ``model_rng`` (default: ``rng``), with no error shared between points
    when ``per_point``."""
    model_rng = model_rng or rng
    n = len(knobs)
    keys = KINDS * (n // len(KINDS))
    kind = [KINDS.index(k) for k in keys]
    kind_rel, kind_skew = map(np.array, zip(*SCATTERS[scatter]))
    rel, skews = kind_rel[kind][:, None], kind_skew[kind]
    truth = np.array(VALUES * (n // len(KINDS))) * rng.uniform(0.8, 1.2, n)
    rho = 0.0 if per_point else rho
    # a packing's error shared by the points of a kind, and its own at each point
    shared = deviates(model_rng, (len(KINDS), packings), kind_skew)[kind]
    model = truth[:, None] * (1 + rel * (np.sqrt(rho) * shared + np.sqrt(1 - rho)
                                         * deviates(model_rng, (n, packings), skews)))
    rock = truth[:, None] * (1 + np.hypot(factor * rel, noise)
                             * deviates(rng, (n, specimens), skews))
    m_mean, m_std = model.mean(1), model.std(1, ddof=1)
    r_mean, r_std = rock.mean(1), rock.std(1, ddof=1)
    rho = {} if per_point else packing_correlation(keys, model)
    s = residual_sigma(keys, m_mean, m_std, [packings] * n, r_mean, [noise] * n,
                       [specimens] * n, r_std, 0.05, rho)
    cal = knobs * truth[:, None]
    residual = m_mean - r_mean
    w = s.whitener()
    p = lack_of_fit(projector(w @ cal) @ (w @ residual), knobs.shape[1], s, cal)[2]
    s = replace(s, model_corr=None)
    w = 1 / s.sigma
    ss, dof, p_ind = lack_of_fit(projector(w[:, None] * cal) @ (w * residual), knobs.shape[1],
                                 s, cal)
    var, _ = pooled(keys, m_mean, m_std, [packings] * n)
    old = np.hypot(np.sqrt([var[k] for k in keys]) * m_mean,
                   np.sqrt((r_std ** 2 + (noise * r_mean) ** 2) / specimens))
    w = 1 / old
    old_p = lack_of_fit(projector(w[:, None] * cal) @ (w * residual), knobs.shape[1])[2]
    spread = scatter_test(keys, (r_mean, r_std, [specimens] * n), (m_mean, m_std, [packings] * n),
                          noise * r_mean, rho)["p_value"]
    # the decision as a p: alarm when either is below ALPHA / 2
    either = min(1.0, 2 * min(p, spread))
    return {"diagnosis (simulated null)": p, "points weighted as independent": p_ind,
            "F, Satterthwaite dof": tail(ss, dof, s.dof),
            "chi-square, same sigmas": tail(ss, dof), "before (sigma counted twice)": old_p,
            "scatter between specimens": spread,
            f"decision: either test below {ALPHA / 2:g}": either}


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sets", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--rho", type=float, default=0.7)
    ap.add_argument("--model-draws", type=int, help="draw the model's packings this many "
                    "times in all, each draw shared by an equal share of the sets (default: "
                    "anew for every set); a p-value is conditional on the model's draw")
    ap.add_argument("--scatter-factor", type=float, default=1.0,
                    help="the rock's specimens scatter this many times the model's packings "
                    "(below 1: less than they)")
    ap.add_argument("--layout", choices=("shared", "per_point"), default="shared",
                    help="the model's packings: the same at every point (default) or "
                    "its own at each")
    ap.add_argument("--scatter", choices=sorted(SCATTERS), default="gaussian",
                    help="6 %% Gaussian scatter for every kind (default), or each kind's "
                    "scatter and skewness as at the quick resolution")
    args = ap.parse_args()
    for name, value, lo, hi in (("--rho", args.rho, 0.0, 1.0),
                                ("--scatter-factor", args.scatter_factor, 0.05, 100.0)):
        if not lo <= value <= hi:
            ap.error(f"{name} {value:g} is outside [{lo:g}, {hi:g}]")
    draws = args.model_draws or args.sets
    if not 1 <= draws <= args.sets:
        ap.error(f"--model-draws {draws} is outside [1, --sets {args.sets}]")
    rng = np.random.default_rng(args.seed)
    # as the calibration knobs do: four that shift each kind of point together
    # (a strength or stiffness scale) and one of no particular shape
    kinds = KINDS * 4
    knobs = np.column_stack([[[1.0 if k == kind else 0.0 for kind in KINDS] for k in kinds],
                             0.3 * rng.standard_normal(len(kinds))])
    ps = {}
    for i in range(args.sets):
        model_rng = None if draws == args.sets else np.random.default_rng(
            [args.seed, i * draws // args.sets])
        for rule, p in one_set(rng, knobs, args.rho, scatter=args.scatter,
                               factor=args.scatter_factor, model_rng=model_rng,
                               per_point=args.layout == "per_point").items():
            ps.setdefault(rule, []).append(p)
    missing = ("nothing missing" if args.scatter_factor == 1 else
               f"specimens scattering {args.scatter_factor:g} x the model's packings")
    model = "its own model draw each" if draws == args.sets else f"{draws} model draw(s)"
    packings = ("packings of its own at each point" if args.layout == "per_point" else
                f"model errors correlated by {args.rho:g} within a kind")
    print(f"{args.sets} lab sets with {missing} ({model}), {packings}, {args.scatter} "
          "scatter\n")
    print("| rule | Kolmogorov-Smirnov p | p < 1 % | p < 5 % | median p |\n|---|---|---|---|---|")
    for rule, p in ps.items():
        p = np.array(p)
        # a decision of two tests is a rate, not a p-value with a distribution
        ks = "-" if rule.startswith("decision") else f"{stats.kstest(p, 'uniform').pvalue:.2g}"
        print(f"| {rule} | {ks} | "
              f"{100 * (p < 0.01).mean():.1f} % | {100 * (p < 0.05).mean():.1f} % | "
              f"{np.median(p):.2f} |")


if __name__ == "__main__":
    main()
