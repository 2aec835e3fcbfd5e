"""improve's fit in words: its lack of fit after the re-run, the search by
re-runs and the profile interval of the effect's size, for the reports and
the command line."""


def rerun_text(res):
    """The re-run fit's own lack of fit in words, or None where improve
    has none (the model without the effect kept, or no degree of freedom
    left to test)."""
    left = res.get("lack_of_fit_after")
    if left is None:
        return None
    said = ("within the noise: the effect explains the misfit" if left["within_noise"]
            else "structure remains after the re-run")
    text = (f"lack of fit after the re-run: weighted misfit {left['misfit']:.1f} on "
            f"{left['dof']} degrees of freedom (knobs and the effect's fitted parameters "
            f"counted), p = {left['p_value']:.2g}: {said}")
    again = res.get("confirmation")
    if again:
        text += (f"; the fit run again on packings none of its runs had (seed "
                 f"{again['seed']}), as the least misfit of several runs is optimistic: "
                 f"misfit {again['misfit']:.1f}, p = {again['p_value']:.2g}, "
                 + ("within the noise there too" if again["within_noise"]
                    else "structure remains there"))
    return text


def refined_text(res):
    """What the linearised fit left and the search by re-runs that followed
    (pipeline.loop.refine), in words; None where no search ran."""
    ref = res.get("refined")
    if not ref:
        return None
    left = ref["lack_of_fit_linear"]
    found = ("ended lower" if res["weighted_rmse_after"] < ref["weighted_rmse_linear"]
             else "found no better point")
    return (f"The fit on the diagnosis' signatures left weighted RMSE "
            f"{ref['weighted_rmse_linear']:.2f} (misfit {left['misfit']:.1f} on {left['dof']} "
            f"degrees of freedom, p = {left['p_value']:.2g}); a search of the effect's "
            f"parameters by re-runs, the knobs re-fitted linearly to each, then of the "
            f"knobs by re-runs with the effect held, {found} ({ref['evaluations']} "
            f"evaluations).")


def profile_text(res):
    """improve's 68 % profile interval of the effect's first parameter, e.g.
    "68 % profile interval of friction from re-runs: 0.13 to 1 (the end of its
    range)"; empty without one."""
    prof = res.get("profile")
    if not prof:
        return ""
    ends = {"rise": "", "range": " (the end of its range)",
            "probed": " (or beyond: the re-runs went no further)",
            "scatter": " (or beyond: the misfit rose there no more than re-runs scatter)"}
    (low, high), (how_low, how_high) = prof["interval"], prof["edges"]
    return (f"68 % profile interval of {prof['parameter']} from re-runs: "
            f"{low:.3g}{ends[how_low]} to {high:.3g}{ends[how_high]}")


def probes_text(prof):
    """The profile's re-runs, e.g. "friction 0.162: misfit +14.7 (re-runs
    scatter it by +- 7.82)", to three figures (an edge needs twice the
    scatter); the scatter part only where the re-runs scatter, and "the
    knobs fitted by re-runs" where the probe's rise is that re-fit's."""
    scatter = dict(prof.get("scatter", ()))
    refitted = prof.get("refitted", ())
    return "; ".join(f"{prof['parameter']} {value:.3g}: misfit {rise:+.3g}"
                     + (f" (re-runs scatter it by +- {scatter[value]:.3g})"
                        if scatter[value] else "")
                     + (", the knobs fitted by re-runs" if value in refitted else "")
                     for value, rise in prof["points"] if value in scatter)
