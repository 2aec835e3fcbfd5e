"""Study definitions: a Python script that defines ``STUDY``, a mapping in
user units. ``load_study`` validates it completely before anything runs, and
every error names the field and the allowed range. The fields, their defaults
and ranges are described in docs/study-format.md.
"""
from dataclasses import dataclass, replace
import json
import os
from pathlib import Path
import re
import runpy

from dem_core.effects import check_effects
from dem_core.lab import Loading
from dem_core.lab.biaxial import check_boundary
from dem_core.lab.brazilian import check_jaws
from pipeline.spec.knobs import scaled_material
from pipeline.spec.layout import check_layout, point_seed_offset
from pipeline.spec.study_calibration import calibration_block, number as _num
from pipeline.spec.microparameters import to_material, to_model
from pipeline.spec.points import (SLENDERNESS, TESTS, TestSpec, default_boundary, grid_problem,
                                  runnable_tests)
from pipeline.spec.resolution import resolution as get_resolution

FIELDS = ("name", "material", "angles_deg", "confinements_mpa", "packings", "tests",
          "resolution", "radii_mm", "mica_thickness_mm", "quartz_thickness_mm",
          "platen_speed", "seed", "description", "calibration", "effects", "brazilian_jaws",
          "lateral_boundary", "institution", "references", "packing_layout")


@dataclass(frozen=True)
class Study:
    """A validated study (user units)."""
    name: str
    material: dict
    angles_deg: tuple
    confinements_mpa: tuple
    packings: int
    tests: tuple
    resolution: str
    radii_mm: tuple
    mica_thickness_mm: float
    quartz_thickness_mm: float
    platen_speed: dict          # {test: m/s}, every test
    seed: int
    description: str = ""
    calibration: dict = None
    effects: dict = None
    brazilian_jaws: str = "flat"
    lateral_boundary: str = default_boundary("triaxial")
    institution: str = ""
    references: str = ""
    source: str = None          # the study file, when loaded from one
    packing_layout: str = "shared"

    def to_json(self):
        """The study as JSON, with no path of this machine in it: the study
        file by name, the calibration data relative to the study file."""
        d = dict(self.__dict__)
        if d["packing_layout"] == "shared":
            # the default leaves the JSON of earlier studies, and the
            # datasets that carry it, as they were
            del d["packing_layout"]
        if self.source:
            d["source"] = Path(self.source).name
            if self.calibration:
                d["calibration"] = dict(self.calibration, measurements=os.path.relpath(
                    self.calibration["measurements"], Path(self.source).resolve().parent))
        return json.dumps(d, sort_keys=True)

    def results_root(self):
        """Where the study's results folder goes unless told: ``results/`` of
        the project when the study file sits in its ``studies/`` folder, else
        ``results/`` beside the study file; ``results/`` of the working
        directory for a study made in code."""
        if not self.source:
            return Path("results")
        home = Path(self.source).resolve().parent
        return (home.parent if home.name == "studies" else home) / "results"

    def model(self):
        """The engine's Model of this study: its SI material and effects."""
        return to_model(self.material, self.effects)

    def with_resolution(self, resolution):
        get_resolution(resolution)
        return Study(**{**self.__dict__, "resolution": resolution})

    def spec(self, test, angle, confinement=0.0, packing=0, slenderness=SLENDERNESS):
        """The TestSpec of one virtual test of this study (``slenderness``:
        height / width of a ucs or triaxial specimen)."""
        return TestSpec(test=test, angle_deg=angle, confinement_mpa=confinement,
                        packing=packing, resolution=self.resolution,
                        mica_thickness_mm=self.mica_thickness_mm,
                        quartz_thickness_mm=self.quartz_thickness_mm,
                        platen_speed=self.platen_speed[test],
                        seed_base=self.seed + (point_seed_offset(test, angle, confinement,
                                                                 slenderness)
                                               if self.packing_layout == "per_point" else 0),
                        radii_mm=self.radii_mm,
                        # the other tests do not depend on it: their task ids should not
                        brazilian_jaws=self.brazilian_jaws if test == "brazilian" else "flat",
                        lateral_boundary=(self.lateral_boundary if test == "triaxial"
                                          else default_boundary(test)),
                        slenderness=slenderness)

    def subset(self, angles_deg=None, confinements_mpa=None, tests=None, packings=None):
        """The same study on part of its grid (e.g. the points a lab would
        measure, on its first ``packings`` packings); ValueError naming the
        field when a value is not in the grid."""
        new = {}
        if packings is not None:
            if not 1 <= packings <= self.packings:
                raise ValueError(f"packings = {packings} is outside the study's range "
                                 f"[1, {self.packings}]")
            new["packings"] = int(packings)
        for field, values in (("angles_deg", angles_deg),
                              ("confinements_mpa", confinements_mpa), ("tests", tests)):
            if values is None:
                continue
            grid = getattr(self, field)
            for v in values:
                if v not in grid:
                    raise ValueError(f"{field}: {_show(v)} is not in the study's grid "
                                     f"({', '.join(_show(g) for g in grid)})")
            new[field] = tuple(g for g in grid if g in values)
        d = {**self.__dict__, **new}
        d["tests"] = runnable_tests(d["confinements_mpa"], d["tests"])
        if not d["tests"]:
            raise ValueError("the subset of the study's grid holds no virtual test")
        return Study(**d)

    def with_packing_layout(self, layout):
        check_layout(layout)
        return Study(**{**self.__dict__, "packing_layout": layout})

    def with_packings(self, packings):
        """The same study on ``packings`` packings per point (its first ones, and
        more): the loop's model narrows its packing scatter this way."""
        return Study(**{**self.__dict__,
                        "packings": _num("packings", packings, 1, 1000, integer=True)})

    def with_effects(self, effects):
        return Study(**{**self.__dict__, "effects": check_effects(effects)})

    def with_material(self, material):
        to_material(material)
        return Study(**{**self.__dict__, "material": material})


def _show(v):
    return f"{v:g}" if isinstance(v, (int, float)) else repr(v)


def _list(field, value):
    if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
        raise ValueError(f"{field} must be a list, got {value!r}")
    value = list(value)
    if not value:
        raise ValueError(f"{field} is empty: the study grid needs at least one value")
    return value


def validate_study(d, base_dir=None):
    """A Study from a user mapping, or ValueError naming the field. Relative
    paths in it are taken from ``base_dir`` (the study file's folder)."""
    if not isinstance(d, dict):
        raise ValueError("STUDY must be a dict")
    unknown = sorted(set(d) - set(FIELDS))
    if unknown:
        raise ValueError(f"study: unknown field {unknown[0]!r}; allowed: {', '.join(FIELDS)}")
    name = d.get("name")
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_\-]+", name):
        raise ValueError(f"study.name = {name!r} must be letters, digits, _ or -")
    if "material" not in d:
        raise ValueError("study.material is missing")
    to_material(d["material"])
    angles = [_num("angles_deg", a, 0.0, 90.0, units="deg")
              for a in _list("angles_deg", d.get("angles_deg"))]
    dup = sorted({a for a in angles if angles.count(a) > 1})
    if dup:
        raise ValueError(f"angles_deg: duplicate angle {dup[0]:g} deg")
    conf = [_num("confinements_mpa", c, 0.0, 1e3, units="MPa")
            for c in _list("confinements_mpa", d.get("confinements_mpa", [0, 2, 4, 6]))]
    dup = sorted({c for c in conf if conf.count(c) > 1})
    if dup:
        raise ValueError(f"confinements_mpa: duplicate confinement {dup[0]:g} MPa")
    packings = _num("packings", d.get("packings", 3), 1, 1000, integer=True)
    tests = _list("tests", d.get("tests", list(TESTS)))
    for t in tests:
        if t not in TESTS:
            raise ValueError(f"tests: unknown test {t!r}; allowed: {', '.join(TESTS)}")
    if len(set(tests)) != len(tests):
        raise ValueError("tests: a test is listed twice")
    problem = grid_problem(conf, tests)
    if problem:
        raise ValueError(f"tests: {problem}")
    resolution = d.get("resolution", "quick")
    get_resolution(resolution)
    radii = d.get("radii_mm", (0.4, 0.6))
    if isinstance(radii, (str, bytes)) or not hasattr(radii, "__len__") or len(radii) != 2:
        raise ValueError(f"radii_mm must be (min, max) in mm, got {radii!r}")
    rmin = _num("radii_mm[0] (min radius)", radii[0], 0.0, 100.0, lo_open=True, units="mm")
    rmax = _num("radii_mm[1] (max radius)", radii[1], 0.0, 100.0, lo_open=True, units="mm")
    if rmin > rmax:
        raise ValueError(f"radii_mm: min radius {rmin:g} mm > max radius {rmax:g} mm")
    hm, hq = (_num(f, d.get(f, 6.0), 0.0, 1e3, lo_open=True, units="mm")
              for f in ("mica_thickness_mm", "quartz_thickness_mm"))
    speed = _speeds(d.get("platen_speed", Loading.platen_speed))
    seed = _num("seed", d.get("seed", 0), 0, 2 ** 31, integer=True)
    for field in ("description", "institution", "references"):
        if not isinstance(d.get(field, ""), str):
            raise ValueError(f"study.{field} must be text")
    effects = check_effects(d.get("effects") or {})
    jaws = d.get("brazilian_jaws", "flat")
    check_jaws(jaws, "brazilian_jaws")
    boundary = d.get("lateral_boundary", default_boundary("triaxial"))
    check_boundary(boundary, "lateral_boundary")
    layout = check_layout(d.get("packing_layout", "shared"))
    calibration = calibration_block(d.get("calibration"), base_dir)
    if calibration:
        scaled_material(d["material"], calibration["start"])   # names the bad knob
    return Study(name, d["material"], tuple(sorted(angles)), tuple(sorted(conf)), packings,
                 tuple(t for t in TESTS if t in tests), resolution, (rmin, rmax), hm, hq,
                 speed, seed, d.get("description", ""), calibration, effects, jaws,
                 boundary, d.get("institution", ""), d.get("references", ""),
                 packing_layout=layout)


def _speeds(value):
    """{test: platen speed [m/s]} from one speed or a mapping by test."""
    if not isinstance(value, dict):
        value = {t: value for t in TESTS}
    unknown = sorted(set(value) - set(TESTS))
    if unknown:
        raise ValueError(f"platen_speed: unknown test {unknown[0]!r}; allowed: "
                         f"{', '.join(TESTS)}")
    return {t: _num(f"platen_speed[{t}]", value.get(t, Loading.platen_speed), 0.0, 10.0,
                    lo_open=True, units="m/s") for t in TESTS}


def load_study(path, resolution=None):
    """Run a study script and validate its ``STUDY``."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"study file {str(path)!r} does not exist")
    try:
        ns = runpy.run_path(str(path))
    except Exception as err:   # a broken script is the user's input error
        raise ValueError(f"study file {path.name}: {type(err).__name__}: {err}") from None
    if "STUDY" not in ns:
        raise ValueError(f"study file {path.name} defines no STUDY")
    study = replace(validate_study(ns["STUDY"], path.parent), source=str(path.resolve()))
    return study.with_resolution(resolution) if resolution else study
