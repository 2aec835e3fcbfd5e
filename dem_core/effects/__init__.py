"""Physical effects a model can switch on: one contract, five effects.

An effect declares its parameters (the value that switches it off, bounds,
units, doc), says what physics it stands for and where that comes from, and
changes the specimen (the contact table) or the test (the platens) when the
specimen is built. Parameter values arrive as numbers in arrays or test
settings at run time, so a new value never recompiles a kernel. At its
off-values an effect changes nothing, bit for bit.

Random choices (which contacts are cracked, each bond's strength) come from a
stream fixed by the packing seed and the effect's name: the same contacts are
picked at every layering angle and for every parameter value, so a change of
value is not confounded with a change of draw.

Each effect lives in its own module, so that a task's cached result depends on the
code of the effects it switches on and on no other.
"""
from dem_core.effects.base import Effect, SpecimenContext
from dem_core.effects.foliation_microcracks import FoliationMicrocracks
from dem_core.effects.foliation_stiffness import FoliationStiffness
from dem_core.effects.platen_friction import PlatenFriction
from dem_core.effects.strength_scatter import StrengthScatter
from dem_core.effects.weak_bedding import WeakBedding

__all__ = ["Effect", "SpecimenContext", "EFFECTS", "get", "check_effects", "WeakBedding",
           "FoliationStiffness", "StrengthScatter", "FoliationMicrocracks", "PlatenFriction"]

EFFECTS = {e.name: e for e in (WeakBedding(), FoliationStiffness(), StrengthScatter(),
                               FoliationMicrocracks(), PlatenFriction())}


def get(name):
    try:
        return EFFECTS[name]
    except KeyError:
        raise ValueError(f"unknown effect {name!r}; the library has: "
                         f"{', '.join(EFFECTS)}") from None


def check_effects(effects):
    """{name: validated values} from {name: {param: value}}; every bad name,
    value or conflicting pair is a ValueError naming it."""
    if not isinstance(effects, dict):
        raise ValueError("effects must map effect names to their parameters")
    out = {name: get(name).check(values) for name, values in effects.items()}
    for name in out:
        for other in get(name).conflicts:
            if other in out:
                raise ValueError(f"effects {name} and {other} conflict: use one of them")
    return out
