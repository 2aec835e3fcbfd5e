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
"""
from dataclasses import dataclass, replace
import math
import zlib

import numpy as np

from dem_core.kernels.flat_joint import SMOOTH, UNBONDED
from dem_core.parameters import Parameter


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


def _changed(fj, **arrays):
    """A new contact table with ``arrays`` replaced and the state the kernels
    update in place copied, so the original stays as it was."""
    fresh = dict(state=fj.state.copy(), fs=fj.fs.copy(), active=fj.active.copy(),
                 dmg=fj.dmg.copy())
    fresh.update(arrays)
    return replace(fj, **fresh)


def _orientation_cos(fj, ctx):
    """|cos| of the angle between each contact's normal and the layering."""
    d = ctx.pos[fj.j] - ctx.pos[fj.i]
    n = d / np.hypot(d[:, 0], d[:, 1])[:, None]
    return np.abs(n @ ctx.layer_direction)


class WeakBedding(Effect):
    name = "weak_bedding"
    # both redefine the bonds of the foliation-parallel interfaces
    conflicts = ("foliation_microcracks",)
    SMOOTH_WITHIN_DEG = 60.0
    summary = ("Weak bedding planes: the contacts that cross a mica-quartz layer "
               "interface get a fraction of the mica-quartz bond strength and their own "
               "sliding friction, and those whose centre line lies within 60 deg of the "
               "layering normal become smooth joints: their normal is the layering normal "
               "instead of the line of centres, so the discs slide along the bedding plane "
               "rather than climbing over one another. Strength falls most where shear on "
               "the bedding is largest, at intermediate angles.")
    reference = ("Mas Ivars D, Pierce ME, Darcel C et al. (2011) The synthetic rock mass "
                 "approach for jointed rock mass modelling. Int J Rock Mech Min Sci 48:219-244")
    parameters = (
        Parameter("strength_ratio", 1.0, 0.05, 1.0, "1",
                  "joint bond strength (tensile and cohesion) over the mica-quartz bond's; "
                  "1 leaves the flat joints in place"),
        Parameter("joint_friction", 0.5, 0.0, 1.5, "1",
                  "sliding friction coefficient on the bedding plane (used when "
                  "strength_ratio < 1)"),
    )

    def is_off(self, values):
        return values["strength_ratio"] == 1.0

    def apply_joints(self, fj, ctx, values):
        if self.is_off(values):
            return fj
        crossing = fj.family == 2
        normal = np.array([-ctx.layer_direction[1], ctx.layer_direction[0]])
        d = ctx.pos[fj.j] - ctx.pos[fj.i]
        proj = d @ normal
        # A pair side by side across the plane would slide straight into each
        # other along a smooth joint (PFC lets them pass through); here such
        # pairs (centre line more than SMOOTH_WITHIN_DEG off the normal) stay
        # flat joints, with the joint's strength and friction.
        aligned = np.abs(proj) >= math.cos(math.radians(self.SMOOTH_WITHIN_DEG)) * np.hypot(
            d[:, 0], d[:, 1])
        smooth = crossing & aligned
        side = np.where(proj >= 0.0, 1.0, -1.0)
        jn = np.where(smooth[:, None], side[:, None] * normal[None, :], fj.jn)
        r = values["strength_ratio"]
        return _changed(
            fj, kind=np.where(smooth, SMOOTH, fj.kind).astype(np.int8), jn=jn,
            g0=np.where(smooth, np.abs(proj), fj.g0),
            sigb=np.where(crossing, r * fj.sigb, fj.sigb),
            cb=np.where(crossing, r * fj.cb, fj.cb),
            mu=np.where(crossing, values["joint_friction"], fj.mu))


class FoliationStiffness(Effect):
    name = "foliation_stiffness"
    summary = ("Stiffness anisotropy of aligned mica: a contact's normal and shear "
               "stiffness grow with the alignment of its normal with the foliation, "
               "k = k0 (1 + (A - 1) cos^4 psi), psi the angle between the contact normal and "
               "the layering (the fourth power, as in the axial compliance of a transversely "
               "isotropic solid, keeps the stiffening to the contacts that carry load along "
               "the layers). Load along the layers (90 deg) stiffens by up to A; load across "
               "them (0 deg) barely changes. The shear stiffness of the contacts whose "
               "interface lies along the foliation is further multiplied by "
               "1 + (S - 1) sin^4 psi: mica's basal planes shear easily, so the shear modulus "
               "on the foliation falls below what the normal stiffnesses imply, and the "
               "Young's modulus dips at intermediate angles, where the load shears the "
               "foliation most.")
    reference = ("Park B, Min K-B (2015) Bonded-particle discrete element modeling of "
                 "mechanical behavior of transversely isotropic rock. Int J Rock Mech Min Sci "
                 "76:243-255; Lekhnitskii SG (1963) Theory of elasticity of an anisotropic "
                 "elastic body. Holden-Day (the shear modulus on the foliation)")
    parameters = (
        Parameter("anisotropy_ratio", 1.0, 0.2, 5.0, "1",
                  "stiffness of a contact along the foliation over one across it"),
        Parameter("shear_ratio", 1.0, 0.05, 1.0, "1",
                  "shear stiffness of a contact whose interface lies along the foliation "
                  "over the same contact's without it (1: no soft foliation shear)"),
    )

    def apply_joints(self, fj, ctx, values):
        if self.is_off(values):
            return fj
        c = _orientation_cos(fj, ctx)
        f = 1.0 + (values["anisotropy_ratio"] - 1.0) * c ** 4
        # sin^4 psi: the interface is along the foliation when the normal is across it
        g = 1.0 + (values["shear_ratio"] - 1.0) * (1.0 - c * c) ** 2
        return _changed(fj, kn=fj.kn * f, ks=fj.ks * f * g)


def weibull_shape(cov):
    """Weibull modulus m whose coefficient of variation is ``cov`` (bisection on
    CoV(m) = sqrt(G(1 + 2/m) / G(1 + 1/m)^2 - 1), decreasing in m)."""
    def cv(m):
        g1, g2 = math.gamma(1 + 1 / m), math.gamma(1 + 2 / m)
        return math.sqrt(g2 / g1 ** 2 - 1)
    lo, hi = 0.3, 1e4
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        if cv(mid) > cov:
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)


class StrengthScatter(Effect):
    name = "strength_scatter"
    summary = ("Heterogeneous bond strength: each contact's tensile strength and "
               "cohesion are multiplied by one Weibull-distributed factor of mean 1 and "
               "the given coefficient of variation, instead of one value per mineral pair. "
               "Weak bonds break early, so strength falls and specimens differ more.")
    reference = ("Potyondy DO, Cundall PA (2004) A bonded-particle model for rock. Int J "
                 "Rock Mech Min Sci 41:1329-1364 (strength distributions); Weibull W (1951) "
                 "J Appl Mech 18:293-297")
    parameters = (Parameter("cov", 0.0, 0.0, 1.0, "1",
                            "coefficient of variation of the bond strengths"),)

    def apply_joints(self, fj, ctx, values):
        if self.is_off(values):
            return fj
        m = weibull_shape(values["cov"])
        u = ctx.draws(self.name, len(fj))
        factor = (-np.log1p(-u)) ** (1.0 / m) / math.gamma(1.0 + 1.0 / m)
        return _changed(fj, sigb=fj.sigb * factor, cb=fj.cb * factor)


class FoliationMicrocracks(Effect):
    name = "foliation_microcracks"
    conflicts = ("weak_bedding",)
    summary = ("Pre-existing foliation-parallel microcracks: a fraction of the contacts "
               "whose interface lies within 30 deg of the foliation plane are unbonded at "
               "genesis and open by APERTURE_RATIO of their half-width, so they carry no "
               "load until closed. Load across the foliation (0 deg) must close them, which "
               "softens the rock most there; along the foliation they are barely loaded.")
    reference = ("Nasseri MHB, Rao KS, Ramamurthy T (2003) Anisotropic strength and "
                 "deformational behavior of Himalayan schists. Int J Rock Mech Min Sci "
                 "40:3-23; Kranz RL (1983) Microcracks in rocks: a review. Tectonophysics "
                 "100:449-480")
    parameters = (Parameter("fraction", 0.0, 0.0, 1.0, "1",
                            "share of the foliation-parallel contacts that are cracked"),)
    APERTURE_RATIO = 0.005
    WITHIN_DEG = 30.0

    def apply_joints(self, fj, ctx, values):
        if self.is_off(values):
            return fj
        # the interface is parallel to the foliation when its normal is across it
        across = _orientation_cos(fj, ctx) <= math.sin(math.radians(self.WITHIN_DEG))
        cracked = across & (ctx.draws(self.name, len(fj)) < values["fraction"])
        state = fj.state.copy()
        state[cracked] = UNBONDED
        g0 = np.where(cracked, fj.g0 - self.APERTURE_RATIO * fj.rbar, fj.g0)
        return _changed(fj, state=state, g0=g0)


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
