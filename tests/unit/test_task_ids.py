"""Task ids: equal inputs and code give equal ids; anything else a new one."""
from pipeline import tasks
from pipeline.materials import PAPER_TABLE3
from pipeline.virtual_test import TestSpec


def test_task_id_depends_on_spec_material_and_code(monkeypatch):
    a = tasks.make_task(TestSpec("ucs", 30.0), PAPER_TABLE3)
    assert tasks.task_id(a) == tasks.task_id(tasks.make_task(TestSpec("ucs", 30.0),
                                                             PAPER_TABLE3))
    assert tasks.task_id(a) != tasks.task_id(tasks.make_task(TestSpec("ucs", 45.0),
                                                             PAPER_TABLE3))
    softer = dict(PAPER_TABLE3, mica_mica=dict(PAPER_TABLE3["mica_mica"], emod_gpa=7.0))
    assert tasks.task_id(a) != tasks.task_id(tasks.make_task(TestSpec("ucs", 30.0), softer))
    before = tasks.task_id(a)
    monkeypatch.setattr(tasks, "code_digest", lambda: "edited-kernel")
    assert tasks.task_id(a) != before
