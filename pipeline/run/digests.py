"""Digests of the code that shapes a task's numbers, which are part of its id.

The engine's core (everything in dem_core but the effects' own modules) and the
pipeline modules a task runs shape every task; an effect's module shapes only
the tasks whose model lists that effect. So editing or adding an effect leaves
every cached result that does not use it valid, and a cached result is still
reused only by the code that made it.
"""
from functools import lru_cache
import hashlib
from itertools import combinations
from pathlib import Path
import sys

import dem_core
from dem_core.effects import EFFECTS
from pipeline.run.cache import source_digest

ENGINE = Path(dem_core.__file__).parent
PIPELINE = Path(__file__).parents[1]
TASK_FILES = [PIPELINE / f for f in ("run/experiment.py", "run/properties.py", "run/tasks.py",
                                     "run/packings.py", "spec/points.py", "spec/resolution.py")]


def effect_file(name):
    """The module that holds the effect ``name``."""
    return Path(sys.modules[type(EFFECTS[name]).__module__].__file__).resolve()


def engine_core_files():
    """dem_core's sources but the effects' own modules."""
    own = {effect_file(name) for name in EFFECTS}
    return [f for f in sorted(ENGINE.rglob("*.py")) if f.resolve() not in own]


@lru_cache(maxsize=1)
def core_digest():
    return source_digest(engine_core_files() + TASK_FILES)


@lru_cache(maxsize=None)
def effect_digest(name):
    return source_digest([effect_file(name)])


def task_digest(effect_names):
    """The digest of the code that shapes a task whose model lists
    ``effect_names`` (at any values: an effect's own code decides what it does
    at its off-values)."""
    names = sorted(effect_names)
    if not names:
        return core_digest()
    blob = core_digest() + "".join(f"|{n}:{effect_digest(n)}" for n in names)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def current_digests():
    """Every digest this code gives a task: one per combination of effects."""
    names = sorted(EFFECTS)
    return {task_digest(c) for k in range(len(names) + 1) for c in combinations(names, k)}


@lru_cache(maxsize=1)
def code_digest():
    """The digest of all the code any task runs, every effect included: what
    made a dataset."""
    return source_digest(sorted(ENGINE.rglob("*.py")) + TASK_FILES)
