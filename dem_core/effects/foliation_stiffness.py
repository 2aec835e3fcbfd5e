"""Stiffness anisotropy of aligned mica, and its soft shear on the foliation."""
from dem_core.effects.base import Effect, changed, orientation_cos
from dem_core.parameters import Parameter


class FoliationStiffness(Effect):
    name = "foliation_stiffness"
    version = 2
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
        # powers as products: numpy's array power is CPU-dispatched (its AVX-512
        # code rounds differently from libm), and a last-bit difference in one
        # stiffness grows into a different test
        c2 = orientation_cos(fj, ctx) ** 2
        f = 1.0 + (values["anisotropy_ratio"] - 1.0) * (c2 * c2)
        # sin^4 psi: the interface is along the foliation when the normal is across it
        s2 = 1.0 - c2
        g = 1.0 + (values["shear_ratio"] - 1.0) * (s2 * s2)
        return changed(fj, kn=fj.kn * f, ks=fj.ks * f * g)
