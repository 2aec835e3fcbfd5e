"""The diagnosis on DEM runs, reduced to tiny specimens: data synthesized with
a hidden platen friction, diagnosed over the whole effects library with two
calibration knobs free. At this size the ranking is not reliable (the
signatures of two packings of 400 discs are noisy: another effect can score
above the hidden one), so only the lack of fit, the hidden effect's
size and identifiability are asserted; ranking it first is the
quick-resolution proof (benchmarks/diagnosis_proof.py)."""
from pathlib import Path
import subprocess
import sys

import pytest

from pipeline.loop.diagnose import diagnose
from pipeline.loop.refine import POLISH
from pipeline.loop.trials import trial_settings
from pipeline.spec.measurements import load_measurements
from pipeline.run.scheduler import open_client
from pipeline.spec.study import load_study
from dem_core.effects import EFFECTS

STUDY = Path(__file__).parent / "studies" / "diag_tiny.py"


def test_trial_settings_move_every_parameter_inside_its_range():
    """The first setting switches the effect on; each further one moves one
    more parameter from there."""
    for e in EFFECTS.values():
        settings = trial_settings(e)
        assert [p for p, _ in settings] == list(e.parameters)
        first = e.parameters[0]
        for p, values in settings:
            assert set(values) == {first.name, p.name}
            assert p.lo <= values[p.name] <= p.hi and values[p.name] != p.default
            assert values[first.name] == settings[0][1][first.name]


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("diag")


@pytest.fixture(scope="module")
def hidden_friction(work):
    csv = work / "hidden.csv"
    subprocess.run([sys.executable, "-m", "pipeline", "synthesize", str(STUDY), "--effect",
                    "platen_friction", "--param", "friction=0.4", "--noise", "0.03",
                    "--seed", "3", "--out", str(csv), "--workdir", str(work),
                    "--no-progress"], check=True, capture_output=True)
    client, cluster = open_client(2)
    try:
        yield diagnose(load_study(STUDY), load_measurements(csv), client,
                       work / "diag_tiny" / "tasks", knobs=["emod_scale", "strength_scale"])
    finally:
        client.close()
        cluster.close()


def test_the_diagnosis_sees_a_misfit_and_sizes_the_hidden_effect(hidden_friction):
    res = hidden_friction
    assert len(res["points"]) == 12
    assert res["verdict"]["p_lack_of_fit"] < 0.01          # something is missing
    row = next(r for r in res["ranking"] if r["effect"] == "platen_friction")
    # with 400 discs the UCS scatter between packings is about 13 %, against a
    # friction effect of about 20 %: suggestive (p near 0.1), not significant at
    # 1 %; the quick-resolution proof (benchmarks/diagnosis_proof.py) is where
    # significance is asserted
    assert row["p_value"] < 0.2
    # the size, too, is the quick proof's to assert within 25 %: here one packing's
    # UCS gains 23-40 % from the friction (it stops failing at a platen) and the
    # other's 3-6 %, so the linearised size is 0.79 +- 0.19; the
    # hidden value must lie within the diagnosis' own uncertainty
    (size,) = row["parameters"]
    assert size["name"] == "friction"
    assert abs(size["implied_value"] - 0.4) <= 2.5 * size["implied_se"]
    assert 0 < size["implied_value"] < 1.0
    # it acts on compression tests only, so re-calibration cannot mimic it
    assert row["aliasing"] < 0.9
    assert {r["effect"] for r in res["ranking"]} == set(EFFECTS)


def _command_json(command, work, *options):
    """The JSON result of a loop command on the hidden-friction measurements.
    They are the model's own packing means, so the model runs those shared
    packings (and the fixture's runs serve the commands' base and knobs)."""
    import json
    res = subprocess.run([sys.executable, "-m", "pipeline", command, str(STUDY),
                          "--measurements", str(work / "hidden.csv"), *options,
                          "--packing-layout", "shared", "--out", str(work), "--json"],
                         capture_output=True, text=True, check=True)
    return json.loads(res.stdout)


def test_the_diagnose_command_writes_its_report(hidden_friction, work):
    out = _command_json("diagnose", work, "--effects", "platen_friction,weak_bedding")
    assert {r["effect"] for r in out["ranking"]} == {"platen_friction", "weak_bedding"}
    report = Path(out["report"]).read_text()
    assert "**Verdict:" in report and "| platen_friction |" in report
    # both of weak_bedding's parameters are sized, with their correlation
    row = next(r for r in out["ranking"] if r["effect"] == "weak_bedding")
    assert [p["name"] for p in row["parameters"]] == ["strength_ratio", "joint_friction"]
    assert "strength_ratio = " in report and "joint_friction = " in report
    assert Path(out["figure"]).stat().st_size > 10_000
    # each residual's variance is the lab's part and the model's; the plan
    # weighs more specimens at each measured point and the model on twice its
    # packings beside the new points
    for p, sigma in zip(out["points"], out["sigma"]):
        assert p["sigma_measured"] ** 2 + p["sigma_model"] ** 2 == pytest.approx(sigma ** 2)
        assert p["packings"] == 2 and p["specimens"] == 1
    plan = out["next_tests"]
    measured = {(p["test"], p["angle_deg"], repr(p["confinement_mpa"])) for p in out["points"]}
    assert plan["repeated"] == len(measured) and 0 < plan["model_share"] < 1
    bad = subprocess.run([sys.executable, "-m", "pipeline", "diagnose", str(STUDY),
                          "--measurements", str(work / "hidden.csv"), "--effects", "gravity"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "unknown effect 'gravity'" in bad.stderr


def test_improve_recovers_the_hidden_value_and_the_error_falls(hidden_friction, work):
    """Switch the hidden effect on and fit it with the two knobs: the fitted
    friction agrees with the hidden 0.4 within its standard error and the
    weighted RMSE falls towards the noise level (1)."""
    from pipeline.loop.improve import improve
    client, cluster = open_client(2)
    try:
        res = improve(load_study(STUDY), load_measurements(work / "hidden.csv"),
                      "platen_friction", client, work / "diag_tiny" / "tasks",
                      knobs=["emod_scale", "strength_scale"], diagnosis=hidden_friction)
    finally:
        client.close()
        cluster.close()
    # the hidden value lies within 2.5 standard errors of the fitted one (the 25 %
    # bar is the quick proof's; see the test above)
    value, se = res["values"]["friction"], res["value_se"]["friction"]
    assert 0 < se and abs(value - 0.4) <= 2.5 * se, res
    assert res["weighted_rmse_after"] < 0.7 * res["weighted_rmse_before"], res
    # the fit's 6, the start it did not take (the diagnosis' trial runs, cached)
    # and the profile's re-runs, at most two per side, with up to POLISH - 1 more
    # for each probe whose knobs were fitted by re-runs
    prof = res["profile"]
    probes = len(prof["points"]) - 1
    assert probes <= 4
    assert res["evaluations"] <= 7 + probes + (POLISH - 1) * len(prof["refitted"])
    low, high = prof["interval"]
    assert low < value < high and prof["parameter"] == "friction"


def test_the_improve_command_writes_before_and_after(hidden_friction, work):
    out = _command_json("improve", work, "--effect", "platen_friction")
    assert out["weighted_rmse_after"] < out["weighted_rmse_before"]
    assert len(Path(out["table"]).read_text().splitlines()) == 13
    assert all(Path(f).stat().st_size > 10_000 for f in out["figures"])
    report = Path(out["report"]).read_text()
    # the diagnosis above wrote the report; improve adds what was added and the error fall
    assert "**Verdict:" in report and "## What was added: platen_friction" in report
    assert "68 % profile interval of friction from re-runs: " in report
    # the re-run is tested as the diagnosis tests the linearised fit: its
    # misfit, whitened with the shared packings' correlation, on the points
    # left after the knobs and the friction
    left = out["lack_of_fit_after"]
    assert left["misfit"] > 0 and 1 <= left["dof"] <= 12 - 2 and 0 < left["p_value"] <= 1
    assert "lack of fit after the re-run: " in report
    assert f"**The loop's answer: {out['answer']}.**" in report
    assert report.count("## What was added") == 1 and "![error fall](error_fall.png)" in report
    assert len(out["figures"]) == 3


def test_a_screening_on_the_same_model_holds_and_agrees(hidden_friction, work):
    """Screened and confirmed on one model, the two diagnoses must agree
    exactly: the same models at every point, the leading candidates in the
    same order with the same scores as in the full ranking."""
    from pipeline.loop.screen import screen_and_confirm
    study = load_study(STUDY)
    client, cluster = open_client(1)
    try:
        res = screen_and_confirm(study, study, load_measurements(work / "hidden.csv"), client,
                                 work / "diag_tiny" / "tasks", keep=2,
                                 knobs=["emod_scale", "strength_scale"])
    finally:
        client.close()
        cluster.close()
    s = res["screening"]
    full = [r["effect"] for r in hidden_friction["ranking"]]
    assert s["coarse_ranking"] == full
    assert [r["effect"] for r in res["ranking"]] == full[:2]
    assert s["top_held"] and s["order_held"]
    scores = {r["effect"]: r["score"] for r in hidden_friction["ranking"]}
    assert all(r["score"] == pytest.approx(scores[r["effect"]]) for r in res["ranking"])
    d = s["disagreement"]
    assert d["compared"] == 12 and d["beyond"] == 0 and d["agree"]
    assert all(p["z"] == 0.0 and p["rel"] == 0.0 for p in d["points"])
    # everything ran in the fixture's diagnosis: the task cache serves both
    assert res["runs_computed"] == 0 and res["runs_cached"] > 0


def test_a_redrawn_model_keeps_the_sensitivities_of_the_study_packings(hidden_friction, work):
    """With model_seed the model's values and their scatter come from packings
    of their own (the null proof redraws them per noise seed); the knob and
    effect sensitivities stay differences on the study's packings, so they are
    the same numbers; with the study's own seed nothing changes."""
    study = load_study(STUDY)
    options = dict(knobs=["emod_scale", "strength_scale"])
    client, cluster = open_client(2)
    try:
        same = diagnose(study, load_measurements(work / "hidden.csv"), client,
                        work / "diag_tiny" / "tasks", model_seed=study.seed, **options)
        other = diagnose(study, load_measurements(work / "hidden.csv"), client,
                         work / "diag_tiny" / "tasks", model_seed=study.seed + 77, **options)
    finally:
        client.close()
        cluster.close()
    assert same["residual"] == hidden_friction["residual"]
    assert same["verdict"] == hidden_friction["verdict"] and same["runs_computed"] == 0
    for key in ("knob_sensitivity", "effect_sensitivity"):
        assert other[key] == hidden_friction[key]
    # only the base model ran anew: 9 tests of 12 quantities on 2 packings
    assert other["runs_computed"] == 9 * study.packings
    before = [p["model"] for p in hidden_friction["points"]]
    after = [p["model"] for p in other["points"]]
    assert all(a != b for a, b in zip(after, before))
    # another draw of packings, the same rock: within a few packing scatters
    for p, b, sg in zip(other["points"], before, other["sigma"]):
        assert abs(p["model"] - b) < 5 * sg, p


def test_bad_diagnose_options_are_one_line_errors(hidden_friction, work):
    for options, says in ((["--screen", "quick"], "coarser than the study's 'tiny' (there is "
                                                  "none)"),
                          (["--screen", "tiny", "--screen-keep", "0"], "--screen-keep"),
                          (["--packing-layout", "random"], "--packing-layout: invalid choice: "
                                                           "'random' (choose from 'shared', "
                                                           "'per_point')"),
                          (["--packings", "0"], "packings = 0 is outside the allowed range "
                                                "[1, 1000]")):
        bad = subprocess.run([sys.executable, "-m", "pipeline", "diagnose", str(STUDY),
                              "--measurements", str(work / "hidden.csv"), *options,
                              "--out", str(work / "bad")],
                             capture_output=True, text=True)
        assert bad.returncode == 2, bad.stderr
        last = bad.stderr.strip().splitlines()[-1]
        assert last.startswith("error:") and says in last, last
        assert "Traceback" not in bad.stderr and not (work / "bad").exists()
