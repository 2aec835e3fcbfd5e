"""Task ids: equal inputs and code give equal ids; anything else a new one, and
an effect's code reaches only the ids of the tasks that list it."""
from dem_core.effects import EFFECTS
from dem_core.model import Model
from pipeline.run import digests, tasks
from pipeline.spec.microparameters import PAPER_TABLE3, to_material
from pipeline.spec.points import TestSpec


def _task(angle, material=PAPER_TABLE3, effects=None):
    return tasks.make_task(TestSpec("ucs", angle), Model.of(to_material(material), effects))


def test_task_id_depends_on_spec_material_and_code(monkeypatch):
    a = _task(30.0)
    assert tasks.task_id(a) == tasks.task_id(_task(30.0))
    assert tasks.task_id(a) != tasks.task_id(_task(45.0))
    softer = dict(PAPER_TABLE3, mica_mica=dict(PAPER_TABLE3["mica_mica"], emod_gpa=7.0))
    assert tasks.task_id(a) != tasks.task_id(_task(30.0, softer))
    before = tasks.task_id(a)
    monkeypatch.setattr(digests, "core_digest", lambda: "edited-kernel")
    assert tasks.task_id(a) != before


def test_an_edited_effect_changes_the_ids_of_the_tasks_that_list_it_and_no_others(monkeypatch):
    bedded = {"weak_bedding": {"strength_ratio": 0.5}}
    both = dict(bedded, platen_friction={"friction": 0.2})
    rubbed = {"platen_friction": {"friction": 0.2}}
    cases = [_task(30.0), _task(30.0, effects=bedded), _task(30.0, effects=both),
             _task(30.0, effects=rubbed)]
    before = [tasks.task_id(t) for t in cases]
    real = digests.effect_digest
    monkeypatch.setattr(digests, "effect_digest",
                        lambda name: "edited" if name == "weak_bedding" else real(name))
    after = [tasks.task_id(t) for t in cases]
    assert [b == a for b, a in zip(before, after)] == [True, False, False, True]


def test_the_effects_modules_are_kept_out_of_the_core_and_every_combination_is_current():
    core = {f.name for f in digests.engine_core_files()}
    assert {"__init__.py", "base.py", "simulation.py"} <= core
    own = {digests.effect_file(name) for name in EFFECTS}
    assert len(own) == len(EFFECTS) and not own & set(digests.engine_core_files())
    current = digests.current_digests()
    assert len(current) == 2 ** len(EFFECTS)
    assert digests.core_digest() in current
    assert digests.task_digest(["strength_scatter", "weak_bedding"]) in current
    # a dataset's digest covers every effect, so it is none of a task's
    assert digests.code_digest() not in current
