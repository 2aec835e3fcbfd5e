"""The diagnosis' verdict from the lack of fit and the ranked candidates.

One rule decides: an effect is named only when the lack of fit after
re-calibration says that something is missing; then the best candidate that
explains the misfit is named, or one that explains a significant part beside
the structure it leaves. A candidate that passes its own test while that
misfit is within the noise (a focused test has more power in its one
direction than the lack of fit over all of them), at the means' level shared
among the candidates, is undecided, in the verdict and in its row: what to
measure next decides it.
"""

NOTHING = "nothing is missing at this noise level"
UNDECIDED = ("significant on its own, undecided: the misfit after re-calibration is "
             "within the noise")


def decide(verdict, rows, alpha):
    """Complete ``verdict`` (with its p_lack_of_fit) from the ranked ``rows``
    (best first, each with its own verdict, p_value and aliased), rewording
    the rows the verdict overrules; ``alpha``: the means' level."""
    if verdict["p_lack_of_fit"] > alpha:
        verdict.update(verdict=NOTHING, effect=None)
        # with no lack of fit to open the gate the candidates' tests are many
        # chances: one counts only at the level shared among them (Bonferroni)
        level = alpha / len(rows) if rows else alpha
        for r in rows:
            if not r["verdict"].startswith("explains"):
                continue
            if r["p_value"] <= level:
                r["verdict"] = UNDECIDED + ("; largely mimicked by re-calibration"
                                            if r["aliased"] else "")
            else:
                r["verdict"] = ("not identifiable from these measurements" if r["aliased"]
                                else "not supported")
        lead = next((r for r in rows if r["verdict"].startswith(UNDECIDED)), None)
        if lead is not None:
            verdict.update(leading=lead["effect"], leading_p=lead["p_value"])
        return verdict
    best = next((r for r in rows if r["verdict"].startswith("explains the misfit")), None)
    # a candidate that explains a significant part is named beside the
    # structure it leaves, so that verdict and ranking tell one story
    part = next((r for r in rows if r["verdict"].startswith("explains part")), None)
    if best is not None:
        verdict.update(verdict=f"missing effect: {best['effect']}", effect=best["effect"])
    elif part is not None:
        verdict.update(verdict="structure remains that no candidate explains in full; "
                       f"{part['effect']} explains part of it", effect=None,
                       partial_effect=part["effect"])
    else:
        verdict.update(verdict="structure remains that no candidate explains", effect=None)
    return verdict


def rerun_promotes(diagnosis, effect, left):
    """Whether improve's re-run of ``effect``, leaving the lack of fit
    ``left`` (rerun_lack_of_fit), overrules the diagnosis: where that says
    structure remains, ``effect`` is its leading candidate and the re-run
    leaves the misfit within the noise. The diagnosis scales an effect's
    signature linearly from one trial setting, far from the off-value; a
    response that curves (a soft foliation shear) explains less there than
    re-run. The knobs' signatures are small steps, so their linearisation is
    not what is in doubt. A re-run that leaves structure does not take back a
    named effect: a few evaluations of noisy runs bound its reach from above."""
    v = diagnosis["verdict"]
    lead = diagnosis["ranking"][0]["effect"] if diagnosis["ranking"] else None
    return not (v["verdict"] == NOTHING or v.get("effect") or effect != lead
                or left is None or not left["within_noise"])


def loop_answer(diagnosis, improved):
    """The loop's answer after the diagnosis and improve of its leading
    candidate: the diagnosis' verdict, except where improve's re-run
    overrules it (rerun_promotes) and the same fit, run on packings none of
    its runs had (``confirmation``), leaves the misfit within the noise as
    well: the fit is the best of its runs, and runs of a bonded-particle
    model scatter, so its own misfit is the least of several draws."""
    v = diagnosis["verdict"]
    left, again = improved.get("lack_of_fit_after"), improved.get("confirmation")
    if (not rerun_promotes(diagnosis, improved["effect"], left) or again is None
            or not again["within_noise"]):
        return v["verdict"]
    return (f"missing effect: {improved['effect']} (re-run, it leaves the misfit within "
            f"the noise, p = {left['p_value']:.2g}, on packings it was not fitted on "
            f"p = {again['p_value']:.2g}; its linearised signature did not)")
