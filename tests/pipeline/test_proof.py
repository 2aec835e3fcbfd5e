"""The hidden-effect proof (pipeline.workflow.proof) reduced to tiny specimens: two
effects hidden in turn on UCS and Brazilian tests at 0, 45 and 90 deg, two
packings. The quick-resolution proof over the whole library is
benchmarks/diagnosis_proof.py."""
from pathlib import Path

import pytest

from pipeline.workflow.proof import prove
from pipeline.workflow.synthesize import UNSEEN
from pipeline.workflow.proof_report import summary_markdown
from pipeline.run.scheduler import open_client
from pipeline.spec.study import load_study

STUDY = Path(__file__).parent / "studies" / "diag_tiny.py"
# not platen_friction: on these 400-disc specimens it is a threshold (one packing
# stops failing at a platen, +23-40 %, the other gains 3-6 %), which two packings
# cannot rank; test_loop and the quick proof cover it
HIDDEN = ("foliation_microcracks", "weak_bedding")


@pytest.fixture(scope="module")
def proof(tmp_path_factory):
    design = load_study(STUDY).subset(confinements_mpa=[0], tests=["ucs", "brazilian"])
    base = tmp_path_factory.mktemp("proof") / design.name
    client, cluster = open_client(2)
    try:
        yield design, base, prove(design, base, client, client.scheduler.address,
                                  null_seeds=2, effects=list(HIDDEN),
                                  log=lambda m: None)
    finally:
        client.close()
        cluster.close()


def test_each_hidden_effect_is_found_sized_and_fitted(proof):
    _, _, res = proof
    assert res["points"] == 9
    for case in res["cases"]:
        assert case["ranked_first"], case["ranking"]
        assert case["recovered_error"] <= 0.25
        assert case["rmse_after"] <= 0.5 * case["rmse_before"]
        # the profile's re-runs bracket the fitted value
        low, high = case["recovered_profile"]["interval"]
        assert low < case["recovered_value"] < high
        # without the hidden effect among the candidates no other is named
        assert not case["left_out_verdict"].startswith("missing effect")
    assert all(v for v in res["criteria_met"].values() if v is not None)


def test_no_hidden_effect_is_no_false_alarm_on_unseen_packings(proof):
    """Each null seed measures packings of its own, none the model's, and the
    model draws its own for each seed, none the study's or a specimen's."""
    design, _, res = proof
    seeds = [n["packing_seed"] for n in res["null"]]
    models = [n["model_seed"] for n in res["null"]]
    assert len(set(seeds)) == 2 and min(seeds) >= design.seed + UNSEEN
    assert len(set(models)) == 2 and min(models) >= design.seed + UNSEEN
    assert all(m - s >= design.packings for m, s in zip(models, seeds))
    assert all(n["verdict"] == "nothing is missing at this noise level" for n in res["null"])
    # two seeds cannot show uniform p-values: not assessed rather than passed
    assert res["criteria_met"]["uniform_p"] is None


def test_the_proof_leaves_its_data_reports_and_summary(proof):
    design, base, res = proof
    folder = base / "diagnosis_proof"
    for name in HIDDEN:
        assert (folder / f"hidden_{name}.csv").is_file()
        assert "**Verdict:" in (folder / name / "report.md").read_text()
    page = summary_markdown(res, design)
    assert "| weak_bedding | strength_ratio = 0.525 | yes |" in page
    for case in res["cases"]:
        # one rule: the diagnosis' verdict, or the top effect named once re-run
        answer = case["loop_answer"]
        assert case["verdict"].startswith(answer) or answer.startswith(
            f"missing effect: {case['top']}")
        assert f"| {case['verdict']} | {answer} |" in page
    assert f"{res['runs']} virtual tests run" in page
