"""Resolution presets: how fine the particles are (recorded in every output)."""
from dataclasses import dataclass


PAPER_RADII_MM = (0.4, 0.6)


@dataclass(frozen=True)
class Resolution:
    """``radius_scale`` multiplies the study's radii (the paper's U(0.4, 0.6) mm
    by default)."""
    name: str
    radius_scale: float
    description: str

    def radii(self, radii_mm=PAPER_RADII_MM):
        """(rmin, rmax) [m] at this resolution."""
        return tuple(1e-3 * r * self.radius_scale for r in radii_mm)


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


def finest_first():
    """The resolution names, finest particles first."""
    return sorted(RESOLUTIONS, key=lambda name: RESOLUTIONS[name].radius_scale)
