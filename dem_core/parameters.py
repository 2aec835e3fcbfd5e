"""The one declared-number type: effects, materials and calibration knobs
each declare their parameters with it, and one ``check`` words every range
error the same way."""
from dataclasses import dataclass


@dataclass(frozen=True)
class Parameter:
    """A number with its default, allowed range [lo, hi] (``lo`` excluded when
    ``lo_open``), units ("1" for none) and a line of documentation. For an
    effect the default is the value that switches it off."""
    name: str
    default: float
    lo: float
    hi: float
    units: str = "1"
    doc: str = ""
    lo_open: bool = False
    integer: bool = False

    @property
    def shown_units(self):
        return "" if self.units == "1" else f" {self.units}"

    def check(self, value, where=None):
        """The value as float (int when ``integer``), or ValueError naming
        ``where`` (default: the name) and the allowed range."""
        where = where or self.name
        units = self.shown_units
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value:
            raise ValueError(f"{where} must be a number{' in' + units if units else ''}, "
                             f"got {value!r}")
        if self.integer and int(value) != value:
            raise ValueError(f"{where} must be a whole number, got {value!r}")
        if (value <= self.lo if self.lo_open else value < self.lo) or value > self.hi:
            left = "(" if self.lo_open else "["
            raise ValueError(f"{where} = {value!r}{units} is outside the allowed range "
                             f"{left}{self.lo:g}, {self.hi:g}]")
        return int(value) if self.integer else float(value)
