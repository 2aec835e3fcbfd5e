"""The diagnosis statistics on linear synthetic data, where the truth is known:
a hidden signature is found, pure noise raises no alarm, a signature the
calibration can mimic is not identifiable, and an unknown one is 'structure
remains'."""
import numpy as np
import pytest

from pipeline.loop.ranking import ALPHA, SIZED_SHARE, projector, rank, sized
from pipeline.loop.verdict import UNDECIDED

N = 35                      # e.g. 7 angles x 5 measured quantities


def world(seed):
    rng = np.random.default_rng(seed)
    cal = rng.normal(size=(N, 3))                       # three calibration knobs
    cands = {f"effect_{k}": rng.normal(size=N) for k in range(5)}
    return rng, cal, cands


def test_the_projector_removes_exactly_what_calibration_can_fit():
    _, cal, _ = world(0)
    p = projector(cal)
    assert np.allclose(p @ cal, 0.0, atol=1e-10)
    assert np.allclose(p @ p, p, atol=1e-10)


@pytest.mark.parametrize("hidden", range(5))
def test_a_hidden_effect_ranks_first_with_its_size(hidden):
    rng, cal, cands = world(hidden)
    sigma = np.full(N, 0.03)
    truth = 0.8 * cands[f"effect_{hidden}"] * 0.03 * 3 + cal @ [0.01, -0.02, 0.005]
    residual = -truth + sigma * rng.normal(size=N)         # model lacks the effect
    verdict, rows = rank(residual, sigma, cal, {k: v * 0.03 * 3 for k, v in cands.items()})
    assert rows[0]["effect"] == f"effect_{hidden}"
    assert verdict["effect"] == f"effect_{hidden}"
    assert abs(rows[0]["implied_change"][0] - 0.8) < 0.15
    assert rows[0]["explained_share"] > 0.7      # the rest is the noise


def test_the_implied_size_standard_error_is_its_scatter_over_noise():
    """The reported s.e. of the implied size is the standard deviation of the
    size over repeated noise draws (unit-weighted residuals, knobs free)."""
    _, cal, cands = world(7)
    sigma = np.full(N, 0.03)
    signature = cands["effect_2"] * 0.03 * 3
    truth = 0.8 * signature
    sizes, ses = [], []
    rng = np.random.default_rng(1)
    for _ in range(400):
        residual = -truth + sigma * rng.normal(size=N)
        _, rows = rank(residual, sigma, cal, {"effect_2": signature})
        sizes.append(rows[0]["implied_change"][0])
        ses.append(rows[0]["implied_se"][0])
    assert np.ptp(ses) < 1e-12                       # it depends on the design only
    assert np.std(sizes) == pytest.approx(ses[0], rel=0.1)
    assert np.mean(sizes) == pytest.approx(0.8, abs=3 * ses[0] / np.sqrt(400))


def test_pure_noise_is_nothing_missing_in_most_seeds():
    alarms = 0
    for seed in range(40):
        rng, cal, cands = world(100 + seed)
        sigma = np.full(N, 0.03)
        residual = cal @ rng.normal(size=3) * 0.01 + sigma * rng.normal(size=N)
        verdict, _ = rank(residual, sigma, cal, cands)
        alarms += verdict["effect"] is not None or verdict["verdict"] != \
            "nothing is missing at this noise level"
    assert alarms <= 2          # alpha = 1 %: at most a rare false alarm


def test_a_signature_recalibration_can_mimic_is_not_identifiable():
    rng, cal, cands = world(3)
    mimic = cal @ [1.0, 0.5, -0.2] + 0.01 * rng.normal(size=N)
    sigma = np.full(N, 0.03)
    residual = -0.1 * cands["effect_0"] + sigma * rng.normal(size=N)
    _, rows = rank(residual, sigma, cal, dict(cands, mimic=mimic))
    row = next(r for r in rows if r["effect"] == "mimic")
    assert row["aliasing"] > 0.99
    assert row["verdict"] == "not identifiable from these measurements"


def test_an_effect_left_out_is_structure_remains():
    rng, cal, cands = world(7)
    sigma = np.full(N, 0.03)
    hidden = rng.normal(size=N)                  # not among the candidates
    residual = -0.15 * hidden + sigma * rng.normal(size=N)
    verdict, rows = rank(residual, sigma, cal, cands)
    assert verdict["verdict"] == "structure remains that no candidate explains"
    assert not any(r["verdict"].startswith("explains the misfit") for r in rows)


def test_an_effect_that_explains_part_is_named_beside_the_structure_left():
    rng, cal, cands = world(7)
    sigma = np.full(N, 0.03)
    unknown = rng.normal(size=N)                 # not among the candidates
    residual = -0.15 * unknown - 0.2 * cands["effect_2"] + sigma * rng.normal(size=N)
    verdict, rows = rank(residual, sigma, cal, cands)
    assert rows[0]["effect"] == "effect_2"
    assert rows[0]["verdict"] == "explains part of the misfit; structure remains"
    assert verdict["verdict"] == ("structure remains that no candidate explains in full; "
                                  "effect_2 explains part of it")
    assert verdict["effect"] is None and verdict["partial_effect"] == "effect_2"


def test_a_candidate_significant_alone_within_the_noise_is_undecided_in_verdict_and_row():
    """A small hidden effect: its own one-parameter test passes (p ~ 1e-4),
    the lack of fit over every direction does not. The verdict decides, and
    the ranking tells the same story: the candidate is not named."""
    rng, cal, cands = world(28)
    sigma = np.full(N, 0.03)
    residual = -0.55 * cands["effect_1"] * 0.03 + sigma * rng.normal(size=N)
    verdict, rows = rank(residual, sigma, cal, cands)
    assert verdict["p_lack_of_fit"] > 0.01 and rows[0]["p_value"] < 0.001
    assert verdict["verdict"] == "nothing is missing at this noise level"
    assert verdict["effect"] is None and verdict["leading"] == "effect_1"
    assert verdict["leading_p"] == rows[0]["p_value"]
    assert rows[0]["effect"] == "effect_1" and rows[0]["verdict"] == UNDECIDED
    assert not any(r["verdict"].startswith("explains") for r in rows)


def test_within_the_noise_a_candidate_counts_alone_only_at_the_level_shared_by_all():
    """Five candidates give five chances: with no lack of fit, p 0.008 from
    one of them is not evidence (its level is 1 % / 5)."""
    rng, cal, cands = world(27)
    sigma = np.full(N, 0.03)
    residual = -0.55 * cands["effect_1"] * 0.03 + sigma * rng.normal(size=N)
    verdict, rows = rank(residual, sigma, cal, cands)
    assert verdict["p_lack_of_fit"] > 0.01 and 0.002 < rows[0]["p_value"] < 0.01
    assert rows[0]["verdict"] == "not supported" and "leading" not in verdict


def test_a_strongly_aliased_effect_the_data_demand_is_named_with_a_warning():
    """Most of the signature is what re-calibration does, but what is left is
    far above the noise: the effect is named, flagged as aliased."""
    rng, cal, cands = world(11)
    strong = cal @ [1.0, 0.5, -0.2] + 0.2 * rng.normal(size=N)
    sigma = np.full(N, 0.03)
    residual = -0.5 * strong + sigma * rng.normal(size=N)
    verdict, rows = rank(residual, sigma, cal, dict(cands, strong=strong))
    row = rows[0]
    assert row["effect"] == "strong" and row["aliasing"] > 0.9 and row["aliased"]
    assert row["verdict"] == ("explains the misfit; largely mimicked by re-calibration, "
                              "confirm with improve")
    assert verdict["effect"] == "strong"
    assert abs(row["implied_change"][0] - 0.5) < 0.05


def test_both_parameters_of_an_effect_are_sized_with_their_joint_errors():
    """A hidden two-parameter effect (sizes 0.6 and -0.4): the implied sizes
    scatter over noise draws as the reported standard errors say, with the
    reported correlation, and the effect ranks first with two degrees of
    freedom."""
    _, cal, cands = world(5)
    sigma = np.full(N, 0.03)
    two = np.column_stack([cands["effect_1"], 0.6 * cands["effect_1"] + cands["effect_3"]])
    two *= 0.09
    truth = two @ [0.6, -0.4]
    rng = np.random.default_rng(3)
    sizes, first = [], None
    for _ in range(400):
        residual = -truth + sigma * rng.normal(size=N)
        verdict, rows = rank(residual, sigma, cal, {"two": two, "other": cands["effect_0"]})
        first = first or rows[0]
        assert rows[0]["effect"] == "two" and rows[0]["determined"] == [True, True]
        sizes.append(rows[0]["implied_change"])
    sizes = np.array(sizes)
    assert np.mean(sizes, axis=0) == pytest.approx([0.6, -0.4], abs=0.02)
    assert np.std(sizes, axis=0) == pytest.approx(first["implied_se"], rel=0.1)
    assert np.corrcoef(sizes.T)[0, 1] == pytest.approx(first["correlation"][0][1], abs=0.08)
    assert first["correlation"][0][1] < -0.3            # the second column shares the first's
    assert first["verdict"] == "explains the misfit" and not first["indistinct"]


def test_two_parameters_with_the_same_signature_cannot_be_told_apart():
    rng, cal, cands = world(9)
    sigma = np.full(N, 0.03)
    s = cands["effect_2"] * 0.09
    twins = np.column_stack([s, 2.0 * s + 0.02 * s.std() * rng.normal(size=N)])
    residual = -0.5 * s + sigma * rng.normal(size=N)
    _, rows = rank(residual, sigma, cal, {"twins": twins})
    (a, b, r), = rows[0]["indistinct"]
    assert (a, b) == (0, 1) and r < -0.95
    assert rows[0]["condition_number"] > 30


def test_a_parameter_with_no_signature_has_no_size_and_takes_no_degree_of_freedom():
    rng, cal, cands = world(4)
    sigma = np.full(N, 0.03)
    s = cands["effect_4"] * 0.09
    residual = -0.7 * s + sigma * rng.normal(size=N)
    _, rows = rank(residual, sigma, cal, {"half": np.column_stack([s, np.zeros(N)])})
    row = rows[0]
    assert row["dof"] == 1 and np.isinf(row["implied_se"][1])
    assert np.isnan(row["implied_change"][1])
    assert row["implied_change"][0] == pytest.approx(0.7, abs=0.1)


def test_an_extra_parameter_that_explains_nothing_costs_the_effect_nothing():
    """A candidate made of the hidden signature plus a noise column: the noise
    column is sized (with its error) but not determined by the data, so the
    effect is scored on one degree of freedom, as the candidate without it."""
    rng, cal, cands = world(12)
    sigma = np.full(N, 0.03)
    s = cands["effect_1"] * 0.09
    residual = -0.2 * s + sigma * rng.normal(size=N)
    padded = np.column_stack([s, rng.normal(size=N) * 0.09])
    _, rows = rank(residual, sigma, cal, {"one": s, "padded": padded})
    one, pad = (next(r for r in rows if r["effect"] == n) for n in ("one", "padded"))
    assert pad["determined"] == [True, False] and pad["dof"] == 1
    assert np.isfinite(pad["implied_se"][1])
    assert pad["score"] == pytest.approx(one["score"], rel=1e-9)
    assert pad["p_value"] == pytest.approx(one["p_value"], rel=1e-9)
    assert pad["implied_change"][0] == pytest.approx(one["implied_change"][0], rel=1e-9)


def test_the_verdict_records_the_level_it_was_decided_at():
    """improve tests its re-run at the diagnosis' own level (1 %, or half
    that beside a scatter test), so the verdict carries it: a lack of fit of
    p is 'nothing is missing' at a level just below p, and not just above."""
    rng, cal, cands = world(7)
    sigma = np.full(N, 0.03)
    residual = sigma * rng.normal(size=N)
    verdict, _ = rank(residual, sigma, cal, cands)
    assert verdict["level"] == ALPHA
    p = verdict["p_lack_of_fit"]
    for level in (p * 0.99, p * 1.01):
        v, _ = rank(residual, sigma, cal, cands, alpha=level)
        assert v["level"] == level
        assert (v["verdict"] == "nothing is missing at this noise level") == (p > level)


def test_a_parameter_left_out_of_the_score_is_sized_when_its_interval_is_narrow():
    """Sized: +- 2 s.e. spans at most SIZED_SHARE of the range, whether or not
    the parameter adds to the score (friction 0-1.5: s.e. 0.09 is, 0.1 is not)."""
    assert sized(0.09, 0.0, 1.5) and not sized(0.1, 0.0, 1.5)
    assert not sized(np.inf, 0.0, 1.5)
    assert SIZED_SHARE == 0.25
    rng, cal, cands = world(12)
    sigma = np.full(N, 0.03)
    s = cands["effect_1"] * 0.09
    residual = -0.2 * s + sigma * rng.normal(size=N)
    padded = {"padded": np.column_stack([s, rng.normal(size=N) * 0.09])}
    se = rank(residual, sigma, cal, padded)[1][0]["implied_se"][1]
    # half-width w of the range: sized once 2 w >= 16 s.e.
    for w, expected in ((8.01 * se, True), (7.99 * se, False)):
        _, rows = rank(residual, sigma, cal, padded, {"padded": [(-1.0, 1.0), (-w, w)]})
        assert rows[0]["determined"][1] is False
        assert rows[0]["sized"][1] is expected
