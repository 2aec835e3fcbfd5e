"""What every command shares: the one-line input error (exit 2), output as
text or JSON, and the parsing of a few option forms."""
import argparse
import json
import math
import sys


class InputError(Exception):
    """Bad user input: reported as one line, exit code 2."""


class Parser(argparse.ArgumentParser):
    def error(self, message):
        raise InputError(f"{self.prog}: {message}")


def emit(args, text, payload):
    if text:
        sys.stdout.write(text.rstrip("\n") + "\n")
    if getattr(args, "json", False):
        sys.stdout.write(json.dumps(payload, default=jsonable) + "\n")


def jsonable(v):
    if hasattr(v, "item"):
        return v.item()
    raise TypeError(f"not JSON serialisable: {type(v)}")


def clean(rec):
    return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in rec.items()}


def load_results(name):
    """(path, the loaded study Dataset) of a results netCDF, or InputError."""
    from pathlib import Path
    import xarray as xr
    path = Path(name)
    if not path.is_file():
        raise InputError(f"results file {str(path)!r} does not exist")
    try:
        with xr.open_dataset(path) as ds:
            return path, ds.load()
    except (OSError, ValueError) as err:
        # xarray's message goes on with install advice; its first line is the point
        first = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise InputError(f"{path.name} is not a study dataset: {first}") from None


def params(pairs):
    out = {}
    for text in pairs or []:
        name, sep, value = text.partition("=")
        if not sep:
            raise InputError(f"--param {text!r} must be NAME=VALUE")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise InputError(f"--param {name.strip()} = {value!r} is not a number") from None
    return out


def numbers(flag, text):
    if text is None:
        return None
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"{flag} {text!r} must be comma-separated numbers") from None
