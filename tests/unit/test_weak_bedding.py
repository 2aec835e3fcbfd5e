"""weak_bedding's contact table: how much of the bedding becomes a joint, and
that a slightly weaker bedding changes a few contacts, not all of them."""
import numpy as np
import pytest

from dem_core.effects import get
from dem_core.kernels.flat_joint import SMOOTH
from dem_core.model import Model
from dem_core.specimen import Layering, build_specimen
from pipeline.run import experiment
from pipeline.spec.microparameters import to_material
from pipeline.spec.points import TestSpec

from effects_material import MATERIAL

SPEC = TestSpec(test="ucs", angle_deg=30.0, resolution="tiny", platen_speed=0.05,
                mica_thickness_mm=12.0, quartz_thickness_mm=12.0)
LOWEST = get("weak_bedding").parameters[0].lo


# a friction no mineral pair of the test material has marks the jointed contacts
MARK = 1.37


def table(ratio, friction=MARK):
    mat = to_material(MATERIAL)
    model = Model.of(mat, {"weak_bedding": {"strength_ratio": ratio,
                                            "joint_friction": friction}})
    layering = Layering(SPEC.angle_deg, 12e-3, 12e-3)
    return build_specimen(experiment.make_packing(SPEC), mat, layering, model).fj


BASE = table(1.0)
CROSSING = BASE.family == 2


@pytest.mark.parametrize("ratio", [0.9, 0.525, LOWEST])
def test_the_jointed_share_of_the_interface_is_one_minus_r_over_its_range(ratio):
    fj = table(ratio)
    jointed = fj.mu == MARK
    assert not np.any(BASE.mu == MARK)
    assert not np.any(jointed & ~CROSSING)
    share = (1.0 - ratio) / (1.0 - LOWEST)
    n = int(CROSSING.sum())
    # the draws are uniform: a binomial count, 4 standard deviations either side
    assert abs(jointed.sum() - share * n) <= 4.0 * np.sqrt(n * share * (1 - share)) + 1e-9
    assert np.all(fj.kind[~jointed] != SMOOTH)
    # every crossing contact keeps r of its strength, jointed or not
    np.testing.assert_allclose(fj.sigb[CROSSING], ratio * BASE.sigb[CROSSING])
    np.testing.assert_array_equal(fj.sigb[~CROSSING], BASE.sigb[~CROSSING])


def test_a_weaker_bedding_joints_the_same_contacts_and_more():
    """The draws are fixed per packing, so moving the ratio down adds joints and
    never swaps them: the response is monotone in the ratio, with no jump."""
    mild, strong = table(0.8), table(0.4)
    assert np.all((mild.kind == SMOOTH) <= (strong.kind == SMOOTH))
    assert (mild.kind == SMOOTH).sum() < (strong.kind == SMOOTH).sum()


def test_the_joint_friction_acts_on_the_jointed_contacts_only():
    fj = table(0.6)
    jointed = fj.mu == MARK
    np.testing.assert_array_equal(fj.mu[~jointed], BASE.mu[~jointed])
    assert np.array_equal(table(0.6, friction=0.2).mu == 0.2, jointed)


def test_the_joint_friction_is_the_slope_of_the_jointed_bonds_strength():
    """Jaeger's plane has one friction: the bonded joint's shear strength is
    r c_b + mu sigma_n (the kernel's Coulomb criterion with tan phi_b = mu), and
    mu is its sliding friction once broken."""
    fj = table(0.6)
    jointed = fj.mu == MARK
    assert jointed.any()
    np.testing.assert_array_equal(fj.tanphi[jointed], MARK)
    np.testing.assert_array_equal(fj.tanphi[~jointed], BASE.tanphi[~jointed])
    assert not np.any(BASE.tanphi == MARK)
