"""What every command shares: the one-line input error (exit 2), output as
text or JSON, and the parsing of a few option forms."""
import argparse
import json
import math
import sys

from pipeline.run.cache import json_default

STUDY_DIMS = ("angle", "packing")


class InputError(Exception):
    """Bad user input: reported as one line, exit code 2."""


class Parser(argparse.ArgumentParser):
    def error(self, message):
        raise InputError(f"{self.prog}: {message}")


def emit(args, text, payload):
    """The command's result on stdout: the text, or with --json the payload as
    one JSON object and nothing else (messages and progress go to stderr)."""
    if getattr(args, "json", False):
        sys.stdout.write(json.dumps(_finite(payload), default=json_default, allow_nan=False)
                         + "\n")
    elif text:
        sys.stdout.write(text.rstrip("\n") + "\n")


def log(message):
    sys.stderr.write(message + "\n")


def _finite(v):
    """NaN and infinities as null, everywhere in ``v``: JSON has no NaN."""
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_finite(x) for x in v]
    if hasattr(v, "item") and getattr(v, "ndim", 1) == 0:
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if hasattr(v, "__fspath__"):
        return str(v)
    return v


def load_results(name):
    """(path, the loaded study Dataset) of a results netCDF, or InputError."""
    from pathlib import Path
    import xarray as xr
    path = Path(name)
    if not path.is_file():
        raise InputError(f"results file {str(path)!r} does not exist")
    try:
        with xr.open_dataset(path) as ds:
            ds = ds.load()
    except (OSError, ValueError) as err:
        # xarray's message goes on with install advice; its first line is the point
        first = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise InputError(f"{path.name} is not a netCDF file: {first}") from None
    missing = [d for d in STUDY_DIMS if d not in ds.dims]
    if missing or "model_version" not in ds.attrs:
        raise InputError(f"{path.name} is not a study dataset (the netCDF `run` writes): it "
                         + (f"has no {', '.join(missing)} dimension" if missing
                            else "has no model_version attribute"))
    return path, ds


def checked(flag, value, lo, hi, units="1", lo_open=False, integer=False):
    """``value`` of option ``flag`` within [lo, hi], or InputError naming both."""
    from dem_core.parameters import Parameter
    try:
        return Parameter(flag, None, lo, hi, units, lo_open=lo_open, integer=integer).check(value)
    except ValueError as err:
        raise InputError(str(err)) from None


def params(pairs):
    return name_values("--param", pairs, "NAME=VALUE")


def name_values(flag, pairs, form):
    """{name: number} of NAME=VALUE strings given to ``flag``; InputError in the
    ``form`` the flag expects when one is not."""
    out = {}
    for text in pairs or []:
        name, sep, value = text.partition("=")
        if not sep:
            raise InputError(f"{flag} {text!r} must be {form}")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise InputError(f"{flag} {name.strip()} = {value!r} is not a number") from None
    return out


def numbers(flag, text):
    if text is None:
        return None
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"{flag} {text!r} must be comma-separated numbers") from None
