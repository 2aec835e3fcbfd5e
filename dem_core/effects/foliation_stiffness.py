"""Compliant foliation: aligned mica softens the rock across its layers and in
shear on them."""
from dem_core.effects.base import Effect, changed, orientation_cos
from dem_core.parameters import Parameter


class FoliationStiffness(Effect):
    name = "foliation_stiffness"
    version = 3
    summary = ("Compliant foliation: mica's basal planes add compliance in series with "
               "each contact, as a set of soft planes adds it to a transversely isotropic "
               "solid. With theta the angle between a contact's normal and the normal to "
               "the layering, its normal compliance grows by (A - 1) cos^4 theta "
               "(load across the layers) plus (1/S - 1) sin^2 2 theta, and its shear "
               "compliance by (1/S - 1) cos^2 2 theta: the second terms are the contact "
               "stiffnesses that resist a shear of the foliation (normal stiffness at 45 deg "
               "to it, shear stiffness along and across it). Load across the layers (0 deg) "
               "softens by up to A, load along them (90 deg) barely changes, and the Young's "
               "modulus dips at intermediate angles, where the load shears the foliation "
               "most. Only softening: a stiffened contact draws load from its neighbours and "
               "breaks early in tension, which an elastic dip in E(angle) does not do.")
    reference = ("Lekhnitskii SG (1963) Theory of elasticity of an anisotropic elastic body. "
                 "Holden-Day (E(angle) of a transversely isotropic solid); Amadei B, Goodman "
                 "RE (1981) A 3-D constitutive relation for fractured rock masses. Proc Int "
                 "Symp Mech Behav Struct Media, Ottawa, 249-268 (soft planes as compliance "
                 "in series); Park B, Min K-B (2015) Bonded-particle discrete element "
                 "modeling of mechanical behavior of transversely isotropic rock. Int J Rock "
                 "Mech Min Sci 76:243-255")
    parameters = (
        Parameter("anisotropy_ratio", 1.0, 0.2, 5.0, "1",
                  "normal stiffness of a contact along the foliation over one across it"),
        Parameter("shear_ratio", 1.0, 0.05, 1.0, "1",
                  "stiffness of the contacts that resist a shear of the foliation over the "
                  "same contacts' without it (1: no soft foliation shear)"),
    )

    def apply_joints(self, fj, ctx, values):
        if self.is_off(values):
            return fj
        # squares as products: numpy's array power is CPU-dispatched (its AVX-512
        # code rounds differently from libm), and a last-bit difference in one
        # stiffness grows into a different test
        along = orientation_cos(fj, ctx) ** 2       # sin^2 theta
        across = 1.0 - along                        # cos^2 theta
        shear_pair = 4.0 * across * along           # sin^2 2 theta
        soft = 1.0 / values["shear_ratio"] - 1.0
        normal = 1.0 + (values["anisotropy_ratio"] - 1.0) * (across * across) + soft * shear_pair
        return changed(fj, kn=fj.kn / normal, ks=fj.ks / (1.0 + soft * (1.0 - shear_pair)))
