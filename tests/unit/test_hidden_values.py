"""Which size the proof hides: the middle of a parameter's range by default,
another on request, every bad request refused before any virtual test."""
import subprocess
import sys
from pathlib import Path

import pytest

from dem_core.effects import get
from pipeline.workflow.proof import hidden_value, prove

ROOT = Path(__file__).resolve().parents[2]


def test_the_default_is_the_middle_of_the_range_and_a_value_is_taken_as_asked():
    assert hidden_value(get("platen_friction")) == (get("platen_friction").parameters[0], 0.5)
    assert hidden_value(get("platen_friction"), 0.1)[1] == 0.1
    assert hidden_value(get("weak_bedding"))[1] == pytest.approx(0.525)


@pytest.mark.parametrize("value, words", [(2.0, "outside the allowed range [0, 1]"),
                                          (0.0, "is its off-value")])
def test_a_value_outside_the_range_or_at_the_off_value_is_refused(value, words):
    with pytest.raises(ValueError, match="hidden platen_friction: friction") as err:
        hidden_value(get("platen_friction"), value)
    assert words in str(err.value)


def test_prove_refuses_a_value_for_an_effect_it_does_not_hide_before_running_anything():
    # no design and no client: the check must come first
    with pytest.raises(ValueError, match="hidden values for platen_friction, which this "
                                         "proof does not hide"):
        prove(None, "unused", None, None, effects=["weak_bedding"],
              hidden={"platen_friction": 0.1})
    with pytest.raises(ValueError, match="unknown effect 'friction'"):
        prove(None, "unused", None, None, effects=["friction"])


@pytest.mark.parametrize("arg, words", [
    ("platen_friction", "must be EFFECT=VALUE"),
    ("platen_friction=x", "platen_friction = 'x' is not a number"),
    ("platen_friction=1.5", "outside the allowed range"),
    ("nothing=0.1", "unknown effect 'nothing'")])
def test_the_proof_script_says_what_is_wrong_in_one_line_and_exits_2(arg, words, tmp_path):
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "diagnosis_proof.py"),
                          "--hidden-value", arg, "--out", str(tmp_path)],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and words in out.stderr
    assert not any(tmp_path.iterdir())
