"""Calibration: the knobs, the lab file checks, and recovery of known knobs
from data the model itself produced (tiny resolution)."""
import copy
import json
import math
from pathlib import Path
import re

import numpy as np
import pytest

from pipeline.calibrate import evaluation, saved, stages
from pipeline.calibrate.saved import calibration_table
from pipeline.calibrate.stages import TOLERANCE, calibrate
from pipeline.loop.diagnose import LOG_STEP, knob_step
from pipeline.spec.knobs import KNOBS, knob_range, scaled_material
from pipeline.spec.measurements import calibration_targets
from pipeline.spec.points import TESTS, Point
from pipeline.spec.quantities import PROPERTIES
from pipeline.run.cache import json_default
from pipeline.run.scheduler import open_client
from pipeline.spec.study import load_study

QUARTZ = Path(__file__).parents[2] / "studies" / "quartz_schist.py"
LAB = """test,angle_deg,confinement_mpa,quantity,value,std
ucs,0,0,peak_stress,{ucs},
ucs,0,0,youngs_modulus,{youngs_modulus},
triaxial,0,4,peak_stress,{p4},
brazilian,0,,tensile_strength,{tensile_strength},
envelope,0,,cohesion,{cohesion},
envelope,0,,friction_angle,{friction_angle},
"""


def _write_lab(folder, ucs=60):
    """lab.csv in ``folder``, the quartz schist's 0 deg values rounded."""
    (folder / "lab.csv").write_text(LAB.format(ucs=ucs, youngs_modulus=33, p4=100,
                                               tensile_strength=6, cohesion=11,
                                               friction_angle=53))


def test_knobs_scale_every_family_and_keep_the_ratios(tiny_study):
    m = scaled_material(tiny_study.material, dict(emod_scale=2.0, strength_scale=0.5,
                                                  cohesion_scale=3.0))
    for fam in ("mica_mica", "quartz_quartz", "mica_quartz"):
        base = tiny_study.material[fam]
        for stiffness in ("emod_gpa", "normal_stiffness_gpa_per_m", "shear_stiffness_gpa_per_m"):
            if stiffness in base:
                assert m[fam][stiffness] == 2.0 * base[stiffness]
        assert m[fam]["tensile_strength_mpa"] == 0.5 * base["tensile_strength_mpa"]
        assert m[fam]["cohesion_mpa"] == 1.5 * base["cohesion_mpa"]
        assert m[fam].get("kratio") == base.get("kratio")
    k = scaled_material(tiny_study.material, dict(kratio_scale=2.0))["mica_quartz"]
    base = tiny_study.material["mica_quartz"]
    assert k["shear_stiffness_gpa_per_m"] == 0.5 * base["shear_stiffness_gpa_per_m"]
    assert k["normal_stiffness_gpa_per_m"] == base["normal_stiffness_gpa_per_m"]
    assert tiny_study.material["mica_mica"]["emod_gpa"] == 30.0     # base untouched


def test_the_fracture_energy_knob_is_fitted_only_where_a_bond_has_one(tiny_study):
    brittle = tiny_study.material
    names = dict((n, k) for n, k, _ in stages.study_stages(brittle))
    assert "fracture_energy_scale" not in names["strength"]
    assert names["strength"] == ("strength_scale", "friction_scale", "cohesion_scale",
                                 "bonded_fraction_scale")
    soft = json.loads(json.dumps(brittle))
    soft["quartz_quartz"]["fracture_energy_j_per_m2"] = 20.0
    names = dict((n, k) for n, k, _ in stages.study_stages(soft))
    assert names["strength"][-1] == "fracture_energy_scale"
    scaled = scaled_material(soft, dict(fracture_energy_scale=1.5))
    assert scaled["quartz_quartz"]["fracture_energy_j_per_m2"] == 30.0
    assert "fracture_energy_j_per_m2" not in scaled["mica_mica"]


@pytest.mark.parametrize("knobs, words", [
    (dict(emod_scale=0.0), "emod_scale = 0.0 is outside the allowed range [0.01, 1000]"),
    (dict(stiffness=2.0), "knob 'stiffness' is unknown"),
    (dict(friction_angle_scale=3.0), "above the allowed 89"),
])
def test_bad_knobs_are_named(tiny_study, knobs, words):
    with pytest.raises(ValueError, match=words.replace("[", r"\[").replace("]", r"\]")):
        scaled_material(tiny_study.material, knobs)


def test_a_knob_range_keeps_the_scaled_material_valid(tiny_study):
    """A fit searching a knob's whole range (improve) never builds a material
    the engine refuses: the friction angle scale stops where the steepest
    family reaches 89 deg."""
    steepest = max(tiny_study.material[f]["friction_angle_deg"]
                   for f in ("mica_mica", "quartz_quartz", "mica_quartz"))
    lo, hi = knob_range("friction_angle_scale", tiny_study.material)
    assert lo == 0.1 and hi == pytest.approx(89.0 / steepest) and hi < 8.0
    top = scaled_material(tiny_study.material, dict(friction_angle_scale=math.exp(math.log(hi))))
    assert max(top[f]["friction_angle_deg"] for f in ("mica_mica", "quartz_quartz")) <= 89.0
    with pytest.raises(ValueError, match="above the allowed 89"):
        scaled_material(tiny_study.material, dict(friction_angle_scale=hi * 1.001))
    assert knob_range("emod_scale", tiny_study.material) == (0.01, 1000.0)


def test_a_knob_sensitivity_steps_down_where_up_would_leave_the_valid_materials(tiny_study):
    """The diagnosis nudges each knob by 10 %; on a family steeper than 89 / 1.105
    deg the friction angle scale steps down instead, and the nudged material is
    one the engine accepts."""
    steep = copy.deepcopy(tiny_study.material)
    steep["quartz_quartz"]["friction_angle_deg"] = 85.0
    assert knob_step("friction_angle_scale", tiny_study.material) == LOG_STEP
    assert knob_step("friction_angle_scale", steep) == -LOG_STEP
    assert knob_step("emod_scale", steep) == LOG_STEP
    nudged = scaled_material(steep, dict(friction_angle_scale=math.exp(-LOG_STEP)))
    assert nudged["quartz_quartz"]["friction_angle_deg"] == pytest.approx(85.0 / math.exp(0.1))
    with pytest.raises(ValueError, match="above the allowed 89"):
        scaled_material(steep, dict(friction_angle_scale=math.exp(LOG_STEP)))


def test_calibration_targets_need_every_quantity(tmp_path):
    path = tmp_path / "lab.csv"
    path.write_text(LAB.format(ucs=60, youngs_modulus=33, p4=100, tensile_strength=6,
                               cohesion=11, friction_angle=53))
    targets, confs, derived = calibration_targets(path, 0.0)
    assert targets == dict(ucs=60, youngs_modulus=33, tensile_strength=6, cohesion=11,
                           friction_angle=53) and confs == [4.0] and not derived
    path.write_text("\n".join(LAB.splitlines()[:-1]).format(
        ucs=60, youngs_modulus=33, p4=100, tensile_strength=6, cohesion=11))
    with pytest.raises(ValueError, match="needs friction_angle"):
        calibration_targets(path, 0.0)
    with pytest.raises(ValueError, match="at 15 deg needs"):
        calibration_targets(path, 15.0)


def test_the_quartz_schist_lab_file_gives_table_4():
    from pathlib import Path
    study = load_study(Path(__file__).parents[2] / "studies" / "quartz_schist.py")
    targets, confs, derived = calibration_targets(study.calibration["measurements"], 0.0)
    assert confs == [2.0, 4.0, 6.0] and not derived
    rows = calibration_table(dict(lab=targets, model=targets,
                                  reference_values=study.calibration["reference_values"]))
    assert [r["lab"] for r in rows] == [59.84, 33, 11.11, 53.17, 6.65]
    # the paper's own PFC2D column, as the study names it
    assert [r["reference"]["paper_pfc2d"] for r in rows] == [57.5, 32.3, 10.54, 53.8, 6.77]
    assert all(r["error_pct"] == 0 for r in rows)


def test_a_study_without_reference_values_has_no_reference_column():
    targets = {q: 1.0 for q in PROPERTIES}
    rows = calibration_table(dict(lab=targets, model=targets))
    assert all(r["reference"] == {} for r in rows)
    assert saved._table_csv(dict(lab=targets, model=targets)).splitlines()[0] == \
        "quantity,lab,model,error_pct"


@pytest.mark.parametrize("refs, message", [
    ("paper", "must map a column name"),
    ({"a b": {}}, "column name 'a b'"),
    ({"paper": {"ucs_mpa": 1.0}}, "unknown property 'ucs_mpa'; allowed: ucs"),
    ({"paper": {"friction_angle": 95.0}}, "reference_values.paper.friction_angle = 95.0 deg "
                                          "is outside the allowed range (0, 90]"),
])
def test_bad_reference_values_are_refused_naming_the_field(refs, message):
    import runpy
    from pipeline.spec.study import validate_study
    d = runpy.run_path(str(QUARTZ))["STUDY"]
    d["calibration"] = dict(d["calibration"], reference_values=refs)
    with pytest.raises(ValueError, match=re.escape(message)):
        validate_study(d, QUARTZ.parent)


def test_a_bad_calibration_block_is_refused_before_anything_runs(tmp_path):
    from conftest import copy_study
    path = copy_study(tmp_path, calibration=dict(measurements="nowhere.csv"))
    with pytest.raises(ValueError, match="nowhere.csv"):
        load_study(path)
    _write_lab(tmp_path)
    path = copy_study(tmp_path, calibration=dict(measurements="lab.csv",
                                                 start=dict(emod_scale=-1)))
    with pytest.raises(ValueError, match="calibration.start.emod_scale"):
        load_study(path)
    path = copy_study(tmp_path, calibration=dict(measurements="lab.csv", packing=2))
    with pytest.raises(ValueError, match="unknown field 'packing'"):
        load_study(path)
    path = copy_study(tmp_path, calibration=dict(measurements="lab.csv", rounds=0))
    with pytest.raises(ValueError, match=r"calibration.rounds = 0 .*\[1, 10\]"):
        load_study(path)


def test_calibration_recovers_knobs_that_made_the_data(tiny_study, tmp_path):
    """Lab values made by the model at known knobs; calibration from all-ones
    must land on values that reproduce them (E and sigma_t within the
    calibration's tolerance) and near the hidden knobs."""
    hidden = dict(emod_scale=1.4, strength_scale=0.75)
    client, cluster = open_client(2)
    try:
        ev = evaluation.AngleEvaluator(tiny_study, client, tmp_path / "tasks", 0.0, [4.0], 1)
        truth = ev.batch([scaled_material(tiny_study.material, hidden)])[0]
        lab = tmp_path / "lab.csv"
        lab.write_text(LAB.format(p4=truth["peak_stress"][4.0], **{
            q: truth[q] for q in PROPERTIES}))
        stages = (("deformability", ("emod_scale",), ("youngs_modulus",)),
                  ("strength", ("strength_scale",), ("tensile_strength",)))
        # sensitivities saved before a change of stages: neither is used nor kept
        stale = {"envelope": [[1.0, 2.0], [3.0, 4.0]], "strength": [[1.0, 2.0], [3.0, 4.0]]}
        result = calibrate(tiny_study, lab, client, tmp_path / "tasks", stages=stages,
                           jacobians=stale, log=lambda m: None)
    finally:
        client.close()
        cluster.close()
    for q in ("youngs_modulus", "tensile_strength"):
        # a stage stops within GOAL at its own point, and a later stage moves the
        # earlier quantities (a weaker bond cracks sooner, which lowers E_t50):
        # the rounds repeat until every quantity is within TOLERANCE
        assert abs(result["model"][q] / truth[q] - 1) <= TOLERANCE, (
            q, result["model"][q], truth[q])
    assert abs(result["knobs"]["emod_scale"] / 1.4 - 1) < 0.1
    assert abs(result["knobs"]["strength_scale"] / 0.75 - 1) < 0.1
    assert result["runs_computed"] > 0 and result["evaluations"] >= 3
    assert set(result["jacobians"]) <= {"deformability", "strength"}
    assert all(np.shape(j) == (1, 1) for j in result["jacobians"].values())
    json.dumps(result, default=json_default)       # saveable as it is


def test_a_finer_resolution_starts_from_the_saved_coarser_calibration(tmp_path):
    """warm_start hands a calibration saved at another resolution from the
    same inputs (knobs and Jacobians) to the next one, and nothing once the
    lab data changed."""
    from conftest import copy_study
    _write_lab(tmp_path)
    study = load_study(copy_study(tmp_path, calibration=dict(measurements="lab.csv")))
    folder = tmp_path / "results"
    earlier = dict(resolution="tiny", knobs=dict(emod_scale=1.3), jacobians=dict(
        deformability=[[0.9]]), key=saved.calibration_key(study),
        lab={q: 1.0 for q in PROPERTIES}, model={q: 1.0 for q in PROPERTIES})
    saved.save(earlier, folder)
    finer = study.with_resolution("quick")
    assert saved.load_saved(finer, folder) is None           # not calibrated at quick yet
    warm = saved.warm_start(finer, folder)
    assert warm["knobs"] == dict(emod_scale=1.3)
    assert warm["jacobians"] == dict(deformability=[[0.9]])
    _write_lab(tmp_path, ucs=61)
    changed = load_study(tmp_path / "study.py").with_resolution("quick")
    assert saved.warm_start(changed, folder) is None


def test_after_a_model_change_the_calibration_restarts_from_the_old_knobs(tmp_path):
    """A calibration saved at the same resolution from other inputs (an older
    model version, say) is not used as the result but is where the new one
    starts; the coarser calibration of the same inputs comes second."""
    from conftest import copy_study
    _write_lab(tmp_path)
    study = load_study(copy_study(tmp_path, calibration=dict(measurements="lab.csv")))
    folder = tmp_path / "results"
    quantities = {q: 1.0 for q in PROPERTIES}
    saved.save(dict(resolution="tiny", knobs=dict(emod_scale=1.3), jacobians={},
                  key=saved.calibration_key(study), lab=quantities, model=quantities), folder)
    saved.save(dict(resolution="quick", knobs=dict(emod_scale=1.1), jacobians={},
                  key="from-an-older-model", lab=quantities, model=quantities), folder)
    quick = study.with_resolution("quick")
    assert saved.load_saved(quick, folder) is None
    assert saved.warm_start(quick, folder)["knobs"] == dict(emod_scale=1.1)


def test_switching_the_brazilian_jaws_asks_for_a_new_calibration(tmp_path):
    """The jaws change the Brazilian strength the knobs were fitted to; flat
    jaws, the default, keep the key of a study that never named them."""
    from conftest import copy_study
    _write_lab(tmp_path)
    calibration = dict(measurements="lab.csv")
    plain = load_study(copy_study(tmp_path, calibration=calibration))
    flat = load_study(copy_study(tmp_path, calibration=calibration, brazilian_jaws="flat"))
    curved = load_study(copy_study(tmp_path, calibration=calibration, brazilian_jaws="curved"))
    assert saved.calibration_key(flat) == saved.calibration_key(plain)
    assert saved.calibration_key(curved) != saved.calibration_key(plain)


def test_a_revised_effect_asks_a_study_that_switches_it_on_for_a_new_calibration(
        tmp_path, monkeypatch):
    """The knobs fitted with an effect on hold only for that effect's numbers;
    a study without it keeps its calibration whatever the effect's version."""
    from conftest import copy_study
    from dem_core.effects import get
    _write_lab(tmp_path)
    calibration = dict(measurements="lab.csv")
    plain = load_study(copy_study(tmp_path, calibration=calibration))
    rubbed = load_study(copy_study(tmp_path, calibration=calibration,
                                   effects={"platen_friction": {"friction": 0.2}}))
    keys = saved.calibration_key(plain), saved.calibration_key(rubbed)
    monkeypatch.setattr(type(get("platen_friction")), "version", 2)
    assert saved.calibration_key(plain) == keys[0]
    assert saved.calibration_key(rubbed) != keys[1]


def test_the_brazilian_strength_may_average_more_packings(tmp_path):
    """calibration.brazilian_packings adds discs, not rectangles, and is part
    of the calibration's key only when it differs from packings; rounds only
    when it differs from its default."""
    from conftest import copy_study
    _write_lab(tmp_path)
    plain = load_study(copy_study(tmp_path, calibration=dict(measurements="lab.csv")))
    same = load_study(copy_study(tmp_path, calibration=dict(measurements="lab.csv",
                                                            brazilian_packings=1)))
    more = load_study(copy_study(tmp_path, calibration=dict(measurements="lab.csv",
                                                            brazilian_packings=3)))
    assert saved.calibration_key(same) == saved.calibration_key(plain)
    assert saved.calibration_key(more) != saved.calibration_key(plain)
    two = load_study(copy_study(tmp_path, calibration=dict(measurements="lab.csv", rounds=2)))
    one = load_study(copy_study(tmp_path, calibration=dict(measurements="lab.csv", rounds=1)))
    assert saved.calibration_key(two) == saved.calibration_key(plain)
    assert saved.calibration_key(one) != saved.calibration_key(plain)
    ev = evaluation.AngleEvaluator(more, None, tmp_path, 0.0, (4.0,), packings=1,
                                   brazilian_packings=3)
    tasks = list(ev.evaluator.tasks(more.model(), ev.points(TESTS)).values())
    assert sorted((t["spec"]["test"], t["spec"]["packing"]) for t in tasks) == [
        ("brazilian", 0), ("brazilian", 1), ("brazilian", 2), ("triaxial", 0), ("ucs", 0)]


def test_a_stale_calibration_moves_with_the_coarse_one_since_it_was_made(tmp_path):
    """A paper calibration made when quick's strength knob was 2.0 restarts,
    after an input change that moved quick's to 1.5, from its own value x 0.75;
    without a recorded reference it restarts from its own knobs."""
    from conftest import copy_study
    _write_lab(tmp_path)
    study = load_study(copy_study(tmp_path, calibration=dict(measurements="lab.csv")))
    folder = tmp_path / "results"
    quantities = {q: 1.0 for q in PROPERTIES}
    quick = study.with_resolution("quick")
    saved.save(dict(resolution="quick", knobs=dict(strength_scale=1.5, emod_scale=3.0),
                  jacobians={}, key=saved.calibration_key(quick), lab=quantities,
                  model=quantities), folder)
    assert saved.reference_knobs(study.with_resolution("paper"), folder) == dict(
        quick=dict(strength_scale=1.5, emod_scale=3.0))
    stale = dict(resolution="paper", knobs=dict(strength_scale=2.4, emod_scale=2.0),
                 jacobians=dict(strength=[[0.9]]), key="made-before-the-change",
                 lab=quantities, model=quantities,
                 reference_knobs=dict(quick=dict(strength_scale=2.0, emod_scale=3.0)))
    saved.save(stale, folder)
    warm = saved.warm_start(study.with_resolution("paper"), folder)
    assert warm["knobs"] == pytest.approx(dict(strength_scale=1.8, emod_scale=2.0))
    assert warm["shifted_by"] == "quick" and warm["jacobians"] == dict(strength=[[0.9]])
    saved.save(dict(stale, reference_knobs={}), folder)
    assert saved.warm_start(study.with_resolution("paper"), folder)["knobs"] == stale["knobs"]


class _LinearRock:
    """An evaluator whose E is linear in the modulus scale (E0 per unit of
    mica-mica E*), recording the size of every batch it is given."""

    def __init__(self, e0, slots):
        self.e0, self.slots, self.batches = e0, slots, []

    def fits_at_once(self, materials, tests):
        return materials <= self.slots

    def batch(self, materials, tests):
        self.batches.append(len(materials))
        return [dict(youngs_modulus=self.e0 * m["mica_mica"]["emod_gpa"]) for m in materials]


@pytest.mark.parametrize("slots, batches", [(2, [2]), (1, [1, 1])])
def test_a_one_knob_stage_sends_its_jacobian_step_with_the_point_when_workers_are_free(
        tiny_study, slots, batches):
    ev = _LinearRock(e0=2.0, slots=slots)
    target = 100.0
    stage = stages._Stage("deformability", ("emod_scale",), ("youngs_modulus",),
                       {k: 1.0 for k in KNOBS}, dict(youngs_modulus=target), tiny_study, ev,
                       [], lambda m: None)
    x = np.log([1.3])
    e = ev.e0 * tiny_study.material["mica_mica"]["emod_gpa"] * 1.3
    assert stage.fun(x)[0] == pytest.approx(e / target - 1)
    jac = stage.jac(x)
    assert ev.batches == batches           # the Jacobian at the point cost no further round
    h = stages.DIFF_STEP
    assert jac[0, 0] == pytest.approx(e * (np.exp(h) - 1) / (target * h))


def test_a_brazilian_disc_broken_at_a_platen_is_flagged_in_the_calibration_table():
    def payload(test, central=None, **rec):
        rec = dict(test=test, **rec)
        if central is not None:
            rec["central_cracks_at_peak"] = central
        return dict(status="ok", record=rec)

    ev = evaluation.AngleEvaluator.__new__(evaluation.AngleEvaluator)  # needs no cluster
    ev.confs = ()
    ucs = payload("ucs", peak_stress_mpa=60.0, youngs_modulus_gpa=33.0)
    split = payload("brazilian", 5, tensile_strength_mpa=7.0)
    platen = payload("brazilian", 0, tensile_strength_mpa=4.0)
    u, b = Point("ucs", 0.0), Point("brazilian", 0.0)
    assert ev._properties({u: [ucs], b: [split]})["brazilian_platen_failures"] == 0
    model = ev._properties({u: [ucs], b: [split, platen]})
    assert model["brazilian_platen_failures"] == 1 and model["tensile_strength"] == 5.5
    lab = dict(ucs=60.0, youngs_modulus=33.0, cohesion=11.0, friction_angle=53.0,
               tensile_strength=6.65)
    model.update(cohesion=11.0, friction_angle=53.0)
    rows = {r["quantity"]: r for r in calibration_table(dict(lab=lab, model=model))}
    assert rows["tensile_strength"]["note"] == stages.PLATEN_NOTE
    assert all("note" not in r for q, r in rows.items() if q != "tensile_strength")


def test_a_jacobian_of_another_form_of_the_stage_is_not_reused():
    """A saved calibration's sensitivities from before a change of STAGES
    (other knobs or quantities) would be a matrix of the wrong shape."""
    names, quantities = ("a", "b", "c"), ("p", "q", "r", "s")
    assert stages._fitting([[1.0, 2.0], [3.0, 4.0]], names, quantities) is None
    assert stages._fitting(None, names, quantities) is None
    fits = np.ones((4, 3)).tolist()
    assert stages._fitting(fits, names, quantities) is fits
