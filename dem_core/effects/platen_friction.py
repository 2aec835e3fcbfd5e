"""End friction between the loading platens and the specimen."""
from dem_core.effects.base import Effect
from dem_core.parameters import Parameter


class PlatenFriction(Effect):
    name = "platen_friction"
    summary = ("End friction between the loading platens and the specimen in the "
               "compression tests: it restrains the ends from expanding sideways, confines "
               "them, raises the peak stress and moves failure from axial splitting to "
               "cones and shear bands. (The Brazilian test keeps its own jaw friction.)")
    reference = ("Hawkes I, Mellor M (1970) Uniaxial testing in rock mechanics "
                 "laboratories. Eng Geol 4:177-285")
    parameters = (Parameter("friction", 0.0, 0.0, 1.0, "1",
                            "platen-specimen friction coefficient"),)

    def test_settings(self, values):
        return {} if self.is_off(values) else {"platen_friction": values["friction"]}
