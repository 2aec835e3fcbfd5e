"""From a packing to a bonded, layered specimen ready for a virtual test."""
from dataclasses import dataclass

import numpy as np

from dem_core.effects import SpecimenContext
from dem_core.flat_joints import bond_draws, build_flat_joints, installation_pairs
from dem_core.layering import assign_labels
from dem_core.simulation import Simulation


@dataclass(frozen=True)
class Layering:
    """Band geometry: layering dip ``angle_deg`` from the horizontal [deg] and
    band thicknesses [m]."""
    angle_deg: float = 0.0
    mica_thickness: float = 0.006
    quartz_thickness: float = 0.006

    def validate(self):
        if not 0.0 <= self.angle_deg <= 90.0:
            raise ValueError(f"layering.angle_deg = {self.angle_deg!r} is outside the "
                             "allowed range [0, 90]")
        for name in ("mica_thickness", "quartz_thickness"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"layering.{name} must be > 0 m")
        return self


def band_phase(packing, layering):
    """Offset of the band pattern, fixed per packing seed (same for every angle)."""
    period = layering.mica_thickness + layering.quartz_thickness
    return float(np.random.default_rng([packing.seed, 1]).uniform(0.0, period))


def installation_gap(packing, material):
    """g_i = installation_gap_ratio x mean radius of the packing [m]."""
    return material.installation_gap_ratio * float(packing.rad.mean())


def build_specimen(packing, material, layering, model=None):
    """A Simulation of the bonded layered specimen, stress-free, no walls.

    Flat joints are installed flush (g0 = current gap) at every pair with gap
    <= g_i. The bonded draws come from the packing seed, so the bonded set does
    not change with the layering angle. ``model`` (a dem_core.model.Model of
    this material) adds its effects to the contact table.
    """
    material.validate()
    layering.validate()
    labels = assign_labels(packing.pos, packing.center, layering.angle_deg,
                           layering.mica_thickness, layering.quartz_thickness,
                           band_phase(packing, layering))
    pi, pj, gaps = installation_pairs(packing.pos, packing.rad,
                                      installation_gap(packing, material))
    draws = bond_draws(np.random.default_rng([packing.seed, 2]), len(pi))
    rot = np.zeros(packing.n)
    fj = build_flat_joints(packing.pos, packing.rad, rot, labels, (pi, pj), gaps, draws,
                           material)
    if model is not None and model.effects:
        a = np.radians(layering.angle_deg)
        ctx = SpecimenContext(packing.pos, packing.rad, np.array([np.cos(a), np.sin(a)]),
                              packing.seed)
        fj = model.apply_joints(fj, ctx)
    return Simulation(packing.pos, packing.rad, labels, material, fj, rot=rot)
