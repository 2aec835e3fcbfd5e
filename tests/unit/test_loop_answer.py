"""The loop's answer after the diagnosis and improve of its leading
candidate: the re-run overrules the linearised diagnosis only where that
said structure remains and the re-run leaves the misfit within the noise,
on its own packings and on packings none of the fit's runs had."""
import pytest

from pipeline.loop.verdict import NOTHING, loop_answer

REMAINS = "structure remains that no candidate explains"


def _diagnosis(verdict, effect=None):
    return dict(verdict=dict(verdict=verdict, effect=effect),
                ranking=[dict(effect="foliation_stiffness"), dict(effect="weak_bedding")])


def _improved(effect="foliation_stiffness", within=True, p=0.3, again=(True, 0.12)):
    left = dict(misfit=4.0, dof=5, p_value=p, within_noise=within)
    confirmation = None if again is None else dict(misfit=8.0, dof=5, p_value=again[1],
                                                   within_noise=again[0], seed=7000)
    return dict(effect=effect, lack_of_fit_after=left, confirmation=confirmation)


def test_a_rerun_within_the_noise_names_the_leading_candidate():
    answer = loop_answer(_diagnosis(REMAINS), _improved())
    assert answer.startswith("missing effect: foliation_stiffness (re-run")
    assert "p = 0.3" in answer and "not fitted on p = 0.12" in answer


@pytest.mark.parametrize("diagnosis, improved", [
    (_diagnosis(REMAINS), _improved(within=False, p=0.002)),      # the re-run leaves it too
    (_diagnosis(REMAINS), _improved(again=(False, 0.003))),       # not on other packings
    (_diagnosis(REMAINS), _improved(again=None)),                 # not confirmed
    (_diagnosis(REMAINS), _improved(effect="weak_bedding")),      # not the leading one
    (_diagnosis(REMAINS), dict(effect="foliation_stiffness", lack_of_fit_after=None)),
    (_diagnosis(NOTHING), _improved()),                           # nothing to explain
    (_diagnosis("missing effect: weak_bedding", "weak_bedding"), _improved()),
])
def test_otherwise_the_diagnosis_verdict_stands(diagnosis, improved):
    assert loop_answer(diagnosis, improved) == diagnosis["verdict"]["verdict"]


def test_a_partial_verdict_is_completed_by_the_rerun():
    partial = ("structure remains that no candidate explains in full; foliation_stiffness "
               "explains part of it")
    assert loop_answer(_diagnosis(partial), _improved()).startswith(
        "missing effect: foliation_stiffness")
