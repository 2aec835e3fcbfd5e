"""Resolution presets: how fine the particles are (recorded in every output)."""
from dataclasses import dataclass


@dataclass(frozen=True)
class Resolution:
    """``radius_scale`` multiplies the paper's radii U(0.4, 0.6) mm."""
    name: str
    radius_scale: float
    description: str

    @property
    def rmin(self):
        return 0.4e-3 * self.radius_scale

    @property
    def rmax(self):
        return 0.6e-3 * self.radius_scale


RESOLUTIONS = {
    "tiny": Resolution("tiny", 4.0, "about 400 discs in the rectangle: tests only"),
    "quick": Resolution("quick", 2.0, "about 1,500 discs: fast iterations"),
    "paper": Resolution("paper", 1.0, "radii 0.4-0.6 mm, about 6,000 discs, as the paper"),
}


def resolution(name):
    try:
        return RESOLUTIONS[name]
    except KeyError:
        raise ValueError(f"resolution = {name!r} is not one of "
                         f"{', '.join(RESOLUTIONS)}") from None
