"""The loop's answer after the diagnosis and improve of its leading
candidate: the re-run overrules the linearised diagnosis only where that
said structure remains and the re-run leaves the misfit within the noise."""
import pytest

from pipeline.loop.verdict import NOTHING, loop_answer

REMAINS = "structure remains that no candidate explains"


def _diagnosis(verdict, effect=None):
    return dict(verdict=dict(verdict=verdict, effect=effect),
                ranking=[dict(effect="foliation_stiffness"), dict(effect="weak_bedding")])


def _improved(effect="foliation_stiffness", within=True, p=0.3):
    left = dict(misfit=4.0, dof=5, p_value=p, within_noise=within)
    return dict(effect=effect, lack_of_fit_after=left)


def test_a_rerun_within_the_noise_names_the_leading_candidate():
    answer = loop_answer(_diagnosis(REMAINS), _improved())
    assert answer.startswith("missing effect: foliation_stiffness (re-run")
    assert "p = 0.3" in answer


@pytest.mark.parametrize("diagnosis, improved", [
    (_diagnosis(REMAINS), _improved(within=False, p=0.002)),      # the re-run leaves it too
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
