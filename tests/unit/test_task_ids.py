"""Task ids: equal inputs and code give equal ids; anything else a new one."""
from dem_core.model import Model
from pipeline.run import tasks
from pipeline.spec.microparameters import PAPER_TABLE3, to_material
from pipeline.spec.points import TestSpec


def _task(angle, material=PAPER_TABLE3):
    return tasks.make_task(TestSpec("ucs", angle), Model.of(to_material(material)))


def test_task_id_depends_on_spec_material_and_code(monkeypatch):
    a = _task(30.0)
    assert tasks.task_id(a) == tasks.task_id(_task(30.0))
    assert tasks.task_id(a) != tasks.task_id(_task(45.0))
    softer = dict(PAPER_TABLE3, mica_mica=dict(PAPER_TABLE3["mica_mica"], emod_gpa=7.0))
    assert tasks.task_id(a) != tasks.task_id(_task(30.0, softer))
    before = tasks.task_id(a)
    monkeypatch.setattr(tasks, "code_digest", lambda: "edited-kernel")
    assert tasks.task_id(a) != before
