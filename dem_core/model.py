"""A model: a material plus the effects switched on. A value, never mutated."""
from dataclasses import dataclass

from dem_core.effects import check_effects, get
from dem_core.material import Material


@dataclass(frozen=True)
class Model:
    """``effects`` is a tuple of (effect name, ((parameter, value), ...)),
    sorted, so that equal models compare and hash equal."""
    material: Material
    effects: tuple = ()

    @classmethod
    def of(cls, material, effects=None):
        return cls(material).with_effects(**(effects or {}))

    def with_effects(self, **effects):
        """A new model with these effects added (or their values replaced);
        unknown names, bad values and conflicting pairs are ValueErrors."""
        merged = dict(self.effect_values())
        merged.update(effects)
        checked = check_effects(merged)
        return Model(self.material, tuple(sorted(
            (name, tuple(sorted(values.items()))) for name, values in checked.items())))

    def effect_values(self):
        return {name: dict(values) for name, values in self.effects}

    def apply_joints(self, fj, ctx):
        for name, values in self.effect_values().items():
            fj = get(name).apply_joints(fj, ctx, values)
        return fj

    def test_settings(self):
        out = {}
        for name, values in self.effect_values().items():
            out.update(get(name).test_settings(values))
        return out
