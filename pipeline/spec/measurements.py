"""Lab measurements: a CSV with one measured value per row,

    test,angle_deg,confinement_mpa,quantity,value,std[,slenderness]

``#`` starts a comment line. Tests and quantities are those of
pipeline.spec.quantities: ucs and triaxial rows report peak_stress [MPa],
youngs_modulus [GPa] or poisson_ratio [-]; brazilian rows tensile_strength
[MPa]; envelope rows (per-angle fits, no confinement) cohesion [MPa] and
friction_angle [deg]. ``std`` (optional) is in the same unit.
``slenderness`` (optional) is a ucs or triaxial specimen's height / width;
empty or absent, the standard 2. Every malformed line is an error naming the
file and line.

Rows repeated at one test, angle, confinement, slenderness and quantity are
replicate specimens: they become one measurement whose value is their mean, whose
``scatter`` is their sample standard deviation and whose ``std`` is the
standard error of the mean, scatter / sqrt(n), with the number of specimens
``n``. The rows' own stds are not added: each specimen's measurement error
is already part of the scatter between them (their RMS, ``own_std``, says
how much of it, for the test of the scatter itself).
"""
import csv
from dataclasses import dataclass
import math
from pathlib import Path

import numpy as np

from pipeline.spec.envelope import mohr_coulomb
from pipeline.spec.points import SLENDERNESS, Point, check_slenderness
from pipeline.spec.quantities import MEASURED_TESTS, PROPERTIES, QUANTITIES, quantities_of

COLUMNS = ("test", "angle_deg", "confinement_mpa", "quantity", "value", "std")
OPTIONAL = ("std", "slenderness")


@dataclass(frozen=True)
class Measurement:
    test: str
    angle_deg: float
    confinement_mpa: float      # nan for brazilian and envelope rows
    quantity: str
    value: float                # the mean of the replicate specimens
    std: float                  # its uncertainty; nan when not given
    line: int                   # the first line
    n: int = 1                  # replicate specimens
    scatter: float = math.nan   # their sample std (specimen to specimen); nan when n = 1
    own_std: float = math.nan   # RMS of the replicate rows' own stds (measurement error)
    slenderness: float = SLENDERNESS    # a ucs or triaxial specimen's height / width

    @property
    def point(self):
        """Where a single virtual test measures it; None for an envelope row."""
        if self.test == "envelope":
            return None
        return Point(self.test, self.angle_deg,
                     0.0 if self.test == "brazilian" else self.confinement_mpa,
                     self.slenderness)

    @property
    def units(self):
        return QUANTITIES[self.quantity].units


def _number(where, name, text, required=True):
    text = (text or "").strip()
    if not text:
        if required:
            raise ValueError(f"{where}: {name} is empty")
        return math.nan
    try:
        v = float(text)
    except ValueError:
        raise ValueError(f"{where}: {name} = {text!r} is not a number") from None
    if not math.isfinite(v):
        raise ValueError(f"{where}: {name} = {text!r} is not a finite number")
    return v


def load_measurements(path):
    """Parse and check a measurements CSV; returns a list of Measurement."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"measurements file {str(path)!r} does not exist")
    lines = [(k, ln) for k, ln in enumerate(path.read_text().splitlines(), 1)
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise ValueError(f"{path.name}: no header and no measurements (empty file)")
    header_line, header = lines[0]
    names = [h.strip() for h in next(csv.reader([header]))]
    missing = [c for c in COLUMNS if c not in names and c not in OPTIONAL]
    if missing:
        raise ValueError(f"{path.name} line {header_line}: missing column {missing[0]!r} "
                         f"(expected {','.join(COLUMNS)})")
    unknown = [c for c in names if c not in COLUMNS + OPTIONAL]
    if unknown:
        raise ValueError(f"{path.name} line {header_line}: unknown column {unknown[0]!r}")
    groups = {}
    for k, text in lines[1:]:
        where = f"{path.name} line {k}"
        cells = next(csv.reader([text]))
        if len(cells) != len(names):
            raise ValueError(f"{where}: {len(cells)} fields, the header has {len(names)}")
        row = dict(zip(names, (c.strip() for c in cells)))
        test = row["test"]
        if test not in MEASURED_TESTS:
            raise ValueError(f"{where}: unknown test {test!r}; allowed: "
                             f"{', '.join(MEASURED_TESTS)}")
        q = row["quantity"]
        if q not in quantities_of(test):
            raise ValueError(f"{where}: unknown quantity {q!r} for a {test} row; allowed: "
                             f"{', '.join(quantities_of(test))}")
        angle = _number(where, "angle_deg", row["angle_deg"])
        if not 0 <= angle <= 90:
            raise ValueError(f"{where}: angle_deg = {angle:g} is outside the allowed range "
                             "[0, 90]")
        conf = _number(where, "confinement_mpa", row["confinement_mpa"], required=False)
        if test in ("brazilian", "envelope") and not math.isnan(conf):
            raise ValueError(f"{where}: a {test} row has no confinement; leave "
                             "confinement_mpa empty")
        if test == "ucs":
            if math.isnan(conf):
                conf = 0.0
            if conf != 0:
                raise ValueError(f"{where}: a ucs row has confinement 0, got {conf:g} MPa "
                                 "(use test triaxial)")
        if test == "triaxial" and not conf > 0:
            raise ValueError(f"{where}: a triaxial row needs confinement_mpa > 0")
        value = _number(where, "value", row["value"])
        lo, hi = QUANTITIES[q].limits
        if not lo <= value <= hi or (value == 0 and q != "poisson_ratio"):
            sign = "negative " if value < 0 else ""
            raise ValueError(f"{where}: {sign}{q} = {value:g} {QUANTITIES[q].units} is outside "
                             "the "
                             f"allowed range ({lo:g}, {hi:g}]")
        std = _number(where, "std", row.get("std", ""), required=False)
        if std < 0:
            raise ValueError(f"{where}: std = {std:g} must be >= 0")
        slender = _slenderness(where, test, row.get("slenderness", ""))
        key = (test, angle, None if math.isnan(conf) else conf, slender, q)
        groups.setdefault(key, []).append(Measurement(test, angle, conf, q, value, std, k,
                                                      slenderness=slender))
    if not groups:
        raise ValueError(f"{path.name}: no measurements after the header")
    return [_replicates(g) for g in groups.values()]


def shape_text(slenderness):
    """`` (H/W 1)`` for a specimen of other than the standard slenderness, else ""."""
    return "" if slenderness == SLENDERNESS else f" (H/W {slenderness:g})"


def _slenderness(where, test, text):
    """The row's slenderness: the standard when the cell is empty; else a
    ucs or triaxial specimen's height / width in the engine's range."""
    if not (text or "").strip():
        return SLENDERNESS
    value = _number(where, "slenderness", text)
    if test == "envelope":
        raise ValueError(f"{where}: an envelope row has no specimen; leave slenderness empty")
    try:
        return check_slenderness(value, test)
    except ValueError as err:
        raise ValueError(f"{where}: {err}") from None


def _replicates(rows):
    """One measurement from the rows of replicate specimens (see the module)."""
    if len(rows) == 1:
        return rows[0]
    values = np.array([m.value for m in rows])
    n = len(rows)
    scatter = float(values.std(ddof=1))
    own = np.array([m.std for m in rows])
    own_std = float(np.sqrt(np.mean(own[np.isfinite(own)] ** 2))) if np.isfinite(own).any() \
        else math.nan
    first = rows[0]
    return Measurement(first.test, first.angle_deg, first.confinement_mpa, first.quantity,
                       float(values.mean()), scatter / math.sqrt(n),
                       first.line, n, scatter, own_std, first.slenderness)


# the per-angle properties a calibration fits, as (test, quantity) rows of the file
CALIBRATED = {(p.test, p.quantity): p.name for p in PROPERTIES.values()}


def derived_envelopes(measurements):
    """Envelope rows (cohesion, friction angle) for the angles that have peak
    stresses at two or more confinements but no envelope rows of their own:
    the Mohr-Coulomb fit of those peaks, as the lab would compute it, on the
    standard specimens (a short one is stronger by its end friction)."""
    given = {m.angle_deg for m in measurements if m.test == "envelope"}
    peaks = {}
    for m in measurements:
        if m.test in ("ucs", "triaxial") and m.quantity == "peak_stress" \
                and m.slenderness == SLENDERNESS:
            peaks.setdefault(m.angle_deg, []).append(m)
    out = []
    for angle, rows in sorted(peaks.items()):
        if angle in given or len({m.confinement_mpa for m in rows}) < 2:
            continue
        c, phi, _, _ = mohr_coulomb([m.confinement_mpa for m in rows], [m.value for m in rows])
        if math.isfinite(c):
            out += [Measurement("envelope", angle, math.nan, q, v, math.nan, rows[0].line)
                    for q, v in (("cohesion", c), ("friction_angle", phi))]
    return out


def calibration_targets(path, angle):
    """{property: lab value} at ``angle`` from a measurements CSV (every
    property of pipeline.spec.quantities.PROPERTIES; the envelope from the
    peak stresses when the file has no envelope rows there), the triaxial
    confinements measured there [MPa], and whether the envelope was so fitted.
    A calibration runs standard specimens, so it takes their rows only."""
    measured = [m for m in load_measurements(path) if m.slenderness == SLENDERNESS]
    derived = [m for m in derived_envelopes(measured) if m.angle_deg == angle]
    rows = [m for m in measured + derived if m.angle_deg == angle]
    targets = {CALIBRATED[(m.test, m.quantity)]: m.value for m in rows
               if (m.test, m.quantity) in CALIBRATED}
    missing = [q for q in PROPERTIES if q not in targets]
    if missing:
        raise ValueError(f"{Path(path).name}: calibration at {angle:g} deg needs "
                         f"{', '.join(missing)} (no such row)")
    confs = sorted(m.confinement_mpa for m in rows
                   if m.test == "triaxial" and m.quantity == "peak_stress")
    if not confs:
        raise ValueError(f"{Path(path).name}: calibration at {angle:g} deg needs "
                         "triaxial peak_stress rows for the Mohr-Coulomb envelope")
    return targets, confs, bool(derived)
