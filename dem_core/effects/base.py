"""What every effect shares: the contract (Effect), what it may look at
(SpecimenContext) and how it returns a changed contact table."""
from dataclasses import dataclass, replace
import zlib

import numpy as np


@dataclass(frozen=True)
class SpecimenContext:
    """What an effect may look at when it changes a specimen."""
    pos: np.ndarray            # disc centres [m]
    rad: np.ndarray            # radii [m]
    layer_direction: np.ndarray   # unit vector along the layering
    seed: int                  # the packing seed

    def draws(self, effect_name, n):
        """n uniform numbers in [0, 1) fixed by the packing seed and the effect."""
        key = zlib.crc32(effect_name.encode())
        return np.random.default_rng([self.seed, 7, key]).random(n)


class Effect:
    """Base of every effect. Subclasses set the class attributes and override
    ``apply_joints`` and/or ``test_settings``."""
    name = ""
    summary = ""               # one paragraph: the physics
    reference = ""             # the literature source
    parameters = ()            # Parameter, ...
    conflicts = ()             # names of effects it cannot be combined with
    # raised whenever the effect's simulated numbers change, as MODEL_VERSION is
    # for the model without effects; a calibration with the effect on is keyed by it
    version = 1

    def check(self, values):
        """Validated {parameter: float}, missing ones at their off-value;
        ValueError naming the effect, the parameter and the allowed range."""
        if not isinstance(values, dict):
            raise ValueError(f"effect {self.name}: parameters must be a mapping, got "
                             f"{values!r}")
        known = {p.name: p for p in self.parameters}
        for k in values:
            if k not in known:
                raise ValueError(f"effect {self.name}: unknown parameter {k!r}; allowed: "
                                 f"{', '.join(known)}")
        return {p.name: p.check(values.get(p.name, p.default), f"effect {self.name}: {p.name}")
                for p in self.parameters}

    def is_off(self, values):
        return all(values[p.name] == p.default for p in self.parameters)

    def apply_joints(self, fj, ctx, values):
        """A new contact table (never a mutation of ``fj``)."""
        return fj

    def test_settings(self, values):
        """Keyword settings for the compression test drivers."""
        return {}


def changed(fj, **arrays):
    """A new contact table with ``arrays`` replaced and the state the kernels
    update in place copied, so the original stays as it was."""
    fresh = dict(state=fj.state.copy(), fs=fj.fs.copy(), active=fj.active.copy(),
                 dmg=fj.dmg.copy())
    fresh.update(arrays)
    return replace(fj, **fresh)


def orientation_cos(fj, ctx):
    """|cos| of the angle between each contact's normal and the layering."""
    d = ctx.pos[fj.j] - ctx.pos[fj.i]
    n = d / np.hypot(d[:, 0], d[:, 1])[:, None]
    return np.abs(n @ ctx.layer_direction)
