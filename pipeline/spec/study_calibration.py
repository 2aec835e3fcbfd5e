"""The ``calibration`` block of a study file: which lab file, at which
angle, on how many packings, from where; validated before anything runs."""
from pathlib import Path
import re

from dem_core.parameters import Parameter
from pipeline.spec.measurements import calibration_targets
from pipeline.spec.quantities import PROPERTIES, QUANTITIES

CALIBRATION_FIELDS = ("measurements", "angle_deg", "packings", "brazilian_packings", "rounds",
                      "start", "reference_values")
ROUNDS = 2           # default number of times the calibration stages repeat


def number(field, value, lo, hi, lo_open=False, integer=False, units="1"):
    return Parameter(field, None, lo, hi, units, lo_open=lo_open, integer=integer).check(value)


def calibration_block(value, base_dir):
    """The validated ``calibration`` mapping of a study file (paths from
    ``base_dir``), or None; ValueError naming the field."""
    if value is None:
        return None
    if not isinstance(value, dict):
        raise ValueError("study.calibration must be a mapping with measurements, "
                         "angle_deg and packings")
    unknown = sorted(set(value) - set(CALIBRATION_FIELDS))
    if unknown:
        raise ValueError(f"study.calibration: unknown field {unknown[0]!r}; allowed: "
                         f"{', '.join(CALIBRATION_FIELDS)}")
    if not isinstance(value.get("measurements"), str):
        raise ValueError("study.calibration.measurements must be the path of a "
                         "measurements CSV")
    path = Path(value["measurements"])
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    angle = number("calibration.angle_deg", value.get("angle_deg", 0.0), 0.0, 90.0,
                   units="deg")
    packings = number("calibration.packings", value.get("packings", 1), 1, 100, integer=True)
    braz = number("calibration.brazilian_packings", value.get("brazilian_packings", packings),
                  1, 100, integer=True)
    rounds = number("calibration.rounds", value.get("rounds", ROUNDS), 1, 10, integer=True)
    calibration_targets(path, angle)     # a bad file fails here, before anything runs
    start = value.get("start", {})
    if not isinstance(start, dict):
        raise ValueError("study.calibration.start must map knob names to values")
    for k, v in start.items():
        number(f"calibration.start.{k}", v, 0.0, 1e6, lo_open=True)
    return dict(measurements=str(path.resolve()), angle_deg=angle, packings=packings,
                brazilian_packings=braz, rounds=rounds, start=dict(start),
                reference_values=reference_values(value.get("reference_values", {})))


def reference_values(value):
    """{column name: {property: value in its table units}}: other models' or
    papers' values shown beside the calibration's in its table."""
    if not isinstance(value, dict):
        raise ValueError("study.calibration.reference_values must map a column name to "
                         "{property: value}")
    for column, values in value.items():
        if not isinstance(column, str) or not re.fullmatch(r"[A-Za-z0-9_]+", column):
            raise ValueError(f"study.calibration.reference_values: column name {column!r} "
                             "must be letters, digits or _")
        if not isinstance(values, dict):
            raise ValueError(f"study.calibration.reference_values.{column} must map "
                             f"properties ({', '.join(PROPERTIES)}) to values")
        for name, v in values.items():
            if name not in PROPERTIES:
                raise ValueError(f"study.calibration.reference_values.{column}: unknown "
                                 f"property {name!r}; allowed: {', '.join(PROPERTIES)}")
            lo, hi = QUANTITIES[PROPERTIES[name].quantity].limits
            number(f"calibration.reference_values.{column}.{name}", v, lo, hi, lo_open=True,
                   units=PROPERTIES[name].units)
    return {c: dict(v) for c, v in value.items()}
