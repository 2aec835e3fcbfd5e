"""What a user meets first: the command line's errors, output and help, the
study dataset as CF tools read it, and where results go."""
import json
import os
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from conftest import STUDY, copy_study
from pipeline.run.dataset import write_netcdf


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "pipeline", *args], capture_output=True,
                          text=True, timeout=600, cwd=cwd)


def one_clear_line(out, *needles):
    """Exit 2, one line on stderr naming what is wrong, nothing on stdout."""
    lines = out.stderr.strip().splitlines()
    assert out.returncode == 2, out.stderr
    assert len(lines) == 1 and "Traceback" not in out.stderr, out.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    assert out.stdout == ""


@pytest.fixture(scope="module")
def not_a_study(tmp_path_factory):
    path = tmp_path_factory.mktemp("foreign") / "temperature.nc"
    xr.Dataset({"t": (("x",), np.arange(3.0), dict(units="K"))}).to_netcdf(path)
    return path


def test_version_and_help_texts():
    out = cli("--version")
    assert out.returncode == 0 and out.stdout.startswith("dem-study ")
    assert "model fj2d-" in out.stdout
    run_help = cli("run", "--help").stdout
    assert "study script: a Python file that defines STUDY" in run_help
    assert "one JSON object on stdout" in run_help
    diagnose_help = cli("diagnose", "--help").stdout
    assert "measurements CSV: test, angle_deg" in diagnose_help
    assert "the effect to add" in cli("improve", "--help").stdout
    assert "hidden effect, one of" in cli("synthesize", "--help").stdout


@pytest.mark.parametrize("command", ["plot", "compare"])
def test_a_netcdf_that_is_not_a_study_is_one_clear_line(command, not_a_study):
    extra = ["--measurements", "x.csv"] if command == "compare" else []
    one_clear_line(cli(command, str(not_a_study), *extra), "temperature.nc",
                   "not a study dataset", "angle")


def test_a_bad_option_value_is_refused_before_anything_runs(local_run, tmp_path):
    one_clear_line(cli("synthesize", str(STUDY), "--seed", "-1", "--out",
                       str(tmp_path / "m.csv"), "--workdir", str(tmp_path)),
                   "--seed = -1", "[0, ")
    assert not (tmp_path / "m.csv").exists() and not (tmp_path / "tiny_study").exists()
    one_clear_line(cli("compare", local_run[1]["output"], "--measurements", "x.csv",
                       "--default-std", "-1"), "--default-std = -1.0", "(0, 1]")
    one_clear_line(cli("synthesize", str(STUDY), "--noise", "2", "--out", "m.csv"),
                   "--noise = 2.0")
    one_clear_line(cli("improve", str(STUDY), "--measurements", "x.csv", "--effect",
                       "platen_friction", "--profile-probes", "7", "--out",
                       str(tmp_path)), "--profile-probes = 7", "[0, 4]")
    one_clear_line(cli("improve", str(STUDY), "--measurements", "x.csv", "--effect",
                       "platen_friction", "--search-runs", "-1", "--out",
                       str(tmp_path)), "--search-runs = -1", "[0, 16]")
    assert not (tmp_path / "tiny_study").exists()


def test_plot_to_an_unwritable_folder_says_so(local_run, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    one_clear_line(cli("plot", local_run[1]["output"], "--out", str(blocker / "figs")),
                   "cannot write the figures there")


def test_plot_against_a_study_without_common_properties_is_refused(local_run, not_a_study):
    one_clear_line(cli("plot", local_run[1]["output"], "--against", str(not_a_study)),
                   "temperature.nc")


def test_plot_with_lab_points_and_a_comparison_names_both_studies(local_run, tmp_path):
    lab = tmp_path / "lab.csv"
    lab.write_text("test,angle_deg,confinement_mpa,quantity,value,std\n"
                   "ucs,0,0,peak_stress,20,1\nbrazilian,60,,tensile_strength,3,0.2\n")
    copy = tmp_path / "other" / "tiny_study.nc"
    copy.parent.mkdir()
    copy.write_bytes(Path(local_run[1]["output"]).read_bytes())
    out = cli("plot", local_run[1]["output"], "--lab", str(lab), "--against", str(copy),
              "--out", str(tmp_path / "figs"), "--json")
    assert out.returncode == 0, out.stderr
    figures = json.loads(out.stdout)
    assert Path(figures["comparison_figure"]).read_bytes()[:4] == b"\x89PNG"


def test_json_output_is_json_only():
    out = cli("effects", "--json")
    assert isinstance(json.loads(out.stdout), list)


def test_results_go_beside_the_project_whatever_the_working_directory(tmp_path):
    project = tmp_path / "project"
    (project / "studies").mkdir(parents=True)
    study = copy_study(project / "studies", angles_deg=[0], confinements_mpa=[0],
                       tests=["ucs"])
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = cli("run", str(study), "--no-progress", "--workers", "1", "--json", cwd=elsewhere)
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    assert Path(summary["output"]) == (project / "results" / "tiny_study" / "tiny"
                                       / "tiny_study.nc")
    assert not (elsewhere / "results").exists()
    again = json.loads(cli("run", str(study), "--no-progress", "--json", cwd=project).stdout)
    assert again["cached"] == 1 and again["output_unchanged"]
    report = cli("cache", str(study), "--json", cwd=elsewhere)
    cache = json.loads(report.stdout)
    assert cache["files"] == 1 and cache["stale"] == 0 and cache["makers"][0]["current"]
    assert cache["makers"][0]["model_version"].startswith("fj2d-")


def test_the_cache_command_reports_and_clears_stale_tasks(tmp_path):
    from pipeline.run.cache import write_cached
    study = copy_study(tmp_path)
    tasks = tmp_path / "results" / "tiny_study" / "tasks"
    write_cached(tasks, "a" * 20, dict(status="ok", model_version="fj2d-0", code_digest="old"))
    write_cached(tasks, "b" * 20, dict(status="ok"))      # written before versions were kept
    out = cli("cache", str(study))
    assert out.returncode == 0, out.stderr
    assert "2 tasks" in out.stdout and "model fj2d-0, code old  (stale" in out.stdout
    assert "model unrecorded" in out.stdout and "--clear-stale" in out.stdout
    cleared = json.loads(cli("cache", str(study), "--clear-stale", "--json").stdout)
    assert cleared["deleted"] == 2 and not list(tasks.glob("*.npz"))
    one_clear_line(cli("cache", str(study), "--clear", "--clear-stale"), "give one")


def test_dataset_units_are_udunits_and_the_file_is_cf(local_run):
    cf_units = pytest.importorskip("cf_units")
    with xr.open_dataset(local_run[1]["output"]) as ds:
        for name, var in ds.variables.items():
            if "units" in var.attrs:
                cf_units.Unit(var.attrs["units"])      # raises on a non-UDUNITS spelling
        assert ds.angle.attrs["units"] == "degree"
        assert ds.friction_angle.attrs["units"] == "degree"
        for key in ("institution", "source", "history", "references", "Conventions"):
            assert ds.attrs[key], key
        study = json.loads(ds.attrs["study"])
        assert study["source"] == "tiny_study.py" and os.sep not in study["source"]
        assert "tiny resolution" in ds.attrs["title"]
        assert list(ds.crack_kind.values[:1]) == ["tension_mica_mica"]
        assert ds.tensile_strength.encoding.get("zlib") or \
            ds.tensile_strength.encoding.get("compression") == "zlib"


def test_tensile_strength_leaves_out_discs_that_broke_at_a_platen(local_run):
    with xr.open_dataset(local_run[1]["output"]) as ds:
        platen = ds.brazilian_central_cracks == 0
        assert "brazilian_central_cracks" in ds.tensile_strength.attrs["ancillary_variables"]
        kept = np.isfinite(ds.tensile_strength)
        assert bool((kept == ~platen).all())
        both = ~platen & np.isfinite(ds.tensile_strength_all)
        assert bool((ds.tensile_strength.where(both) == ds.tensile_strength_all.where(both))
                    .where(both, True).all())


def test_rewriting_the_same_study_leaves_the_file_untouched(local_run, tmp_path):
    with xr.open_dataset(local_run[1]["output"]) as ds:
        ds = ds.load()
    path, written = write_netcdf(ds, tmp_path / "s.nc")
    assert written
    before = path.read_bytes()
    ds.attrs.update(created="2030-01-01T00:00:00+00:00", history="later", git_commit="f" * 40)
    _, written = write_netcdf(ds, path)
    assert not written and path.read_bytes() == before
    ds["peak_stress"][0, 0, 0] += 1.0
    _, written = write_netcdf(ds, path)
    assert written and path.read_bytes() != before


def test_the_template_study_is_valid_and_runs_a_point():
    from pipeline.spec.study import load_study
    template = Path(__file__).parents[2] / "studies" / "template.py"
    study = load_study(template)
    assert study.name == "my_rock" and not study.calibration
    out = cli("test-one", "--study", str(template), "--test", "ucs", "--angle", "30",
              "--resolution", "tiny", "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["peak_stress_mpa"] > 0
