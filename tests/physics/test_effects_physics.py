"""Each effect of the library shows its physical signature, in the direction
physics predicts, on tiny specimens (12 mm bands, about 400 discs). Tests pair
runs on the same packing, so the packing scatter cancels in the differences."""
from functools import lru_cache

import numpy as np

from dem_core.model import Model
from pipeline.run import experiment
from pipeline.spec.microparameters import to_material
from pipeline.spec.points import TestSpec
from effects_material import MATERIAL


@lru_cache(maxsize=None)
def ucs(angle, effects=(), packing=0, test="ucs", slenderness=2.0):
    spec = TestSpec(test=test, angle_deg=angle, resolution="tiny", packing=packing,
                    platen_speed=0.05, mica_thickness_mm=12.0, quartz_thickness_mm=12.0,
                    slenderness=slenderness)
    model = Model.of(to_material(MATERIAL), {name: dict(values) for name, values in effects})
    rec, res = experiment.run(spec, model)
    return rec, res


def effect(name, **values):
    return ((name, tuple(sorted(values.items()))),)


def change(quantity, angle, eff, packing=0, slenderness=2.0):
    base = ucs(angle, (), packing, slenderness=slenderness)[0][quantity]
    return (ucs(angle, eff, packing, slenderness=slenderness)[0][quantity] - base) / base


def test_weak_bedding_lowers_strength_most_at_intermediate_angles():
    """Jaeger's single plane of weakness: sliding on the bedding governs between
    about 30 and 70 deg; across (0 deg) the bedding is clamped shut."""
    eff = effect("weak_bedding", strength_ratio=0.2, joint_friction=0.3)
    drop = {a: -change("peak_stress_mpa", a, eff) for a in (0, 45, 90)}
    assert drop[45] > 0.5, drop
    assert drop[0] < 0.25, drop
    assert drop[45] > drop[0] + 0.3 and drop[45] > drop[90] + 0.15, drop


def test_a_rougher_bedding_joint_holds_more_where_the_plane_slides():
    """Jaeger: the plane slips at 2 (c_w + mu sigma_3) / ((1 - mu cot beta) sin 2 beta).
    Unconfined at 45 deg a plane of friction 0.1 fails at 2.2 c_w; one of friction 1
    cannot slip at all (1 - mu cot beta = 0), so the matrix governs. The bedding joint
    is many short contacts, not one plane: a rough one must win back at least a third
    of what a smooth one loses against the matrix."""
    def peak(mu):
        return ucs(45, effect("weak_bedding", strength_ratio=0.3, joint_friction=mu))[0][
            "peak_stress_mpa"]
    matrix, smooth, rough = ucs(45)[0]["peak_stress_mpa"], peak(0.1), peak(1.0)
    assert rough - smooth > (matrix - smooth) / 3.0, (matrix, smooth, rough)


def test_weak_bedding_fades_out_towards_its_off_value():
    """A bedding 5 % weaker than the boundaries it replaces changes the strength by
    little at every angle: the diagnosis scales the signature it measures at one
    setting linearly from the off-value, which needs no jump at switch-on."""
    eff = effect("weak_bedding", strength_ratio=0.95, joint_friction=0.5)
    moved = {a: abs(change("peak_stress_mpa", a, eff)) for a in (0, 45, 90)}
    assert max(moved.values()) < 0.08, moved


def test_foliation_stiffness_lowers_E_across_the_layers_not_along():
    """Soft planes in series with the layers (Amadei and Goodman 1981): load
    across them (0 deg) passes every plane and softens by their compliance; load
    along them (90 deg) runs beside the planes, through contacts that keep their
    normal stiffness."""
    eff = effect("foliation_stiffness", anisotropy_ratio=3.0)
    drop = {a: -change("youngs_modulus_gpa", a, eff) for a in (0, 90)}
    assert drop[0] > 0.3, drop
    assert 0.0 <= drop[90] < 0.25 * drop[0], drop


def test_soft_foliation_shear_lowers_E_most_at_intermediate_angles():
    """A transversely isotropic solid with a soft shear modulus G on the
    foliation (Lekhnitskii 1963): 1/E(beta) gains (1/G) sin^2 beta cos^2 beta,
    largest at 45 deg and nil across (0 deg) or along (90 deg) the layers. The
    discs' contacts that resist that shear also carry some of the load at 0 and
    90 deg, so E falls there too, but least: E(45) / E(0) and E(45) / E(90)
    fall."""
    eff = effect("foliation_stiffness", shear_ratio=0.2)
    drops = [{a: -change("youngs_modulus_gpa", a, eff, k) for a in (0, 45, 90)}
             for k in range(3)]
    for d in drops:
        assert d[45] > max(d[0], d[90]), drops
    mean = {a: np.mean([d[a] for d in drops]) for a in (0, 45, 90)}
    assert mean[45] > 0.15, mean
    # the relative dip: E(45) / E(angle) falls by at least a fifth
    for a in (0, 90):
        assert (1.0 - mean[45]) / (1.0 - mean[a]) < 0.8, mean


def test_foliation_microcracks_soften_most_across_the_layers():
    """Open cracks parallel to the foliation are closed by load across it
    (0 deg) and barely loaded along it (90 deg) (Walsh 1965)."""
    eff = effect("foliation_microcracks", fraction=0.6)
    drop = {a: -change("youngs_modulus_gpa", a, eff) for a in (0, 90)}
    assert drop[0] > 0.25, drop
    assert drop[0] > drop[90] + 0.1, drop


def _end_share(res, height=0.108, zone=0.15):
    y = res.cracks["y"] - res.final["pos"][:, 1].min()
    return float(np.mean((y < zone * height) | (y > (1 - zone) * height)))


def test_platen_friction_raises_ucs_and_keeps_cracks_out_of_the_ends():
    """End friction confines the specimen ends (Hawkes and Mellor 1970): the
    peak rises and cracking moves away from the platens."""
    eff = effect("platen_friction", friction=0.5)
    gains, ends = [], []
    for k in range(3):
        gains.append(change("peak_stress_mpa", 0, eff, k))
        ends.append(_end_share(ucs(0, eff, k)[1]) - _end_share(ucs(0, (), k)[1]))
    assert np.mean(gains) > 0.08 and min(gains) > 0.0, gains
    assert max(ends) < 0.0, ends


def test_platen_friction_raises_a_short_specimens_strength_more():
    """The platens' end friction confines a cone at each end; in a short
    specimen the cones take up most of its height, so the same friction
    raises its strength more (the reason ISRM asks for a slenderness of
    2-3, Hawkes and Mellor 1970). Without friction the shape hardly matters."""
    eff = effect("platen_friction", friction=0.5)
    short = [change("peak_stress_mpa", 0, eff, k, slenderness=1.0) for k in range(3)]
    slender = [change("peak_stress_mpa", 0, eff, k) for k in range(3)]
    assert np.mean(short) > 1.5 * np.mean(slender) > 0.0, (short, slender)
    plain = [ucs(0, (), k, slenderness=1.0)[0]["peak_stress_mpa"]
             / ucs(0, (), k)[0]["peak_stress_mpa"] for k in range(3)]
    assert abs(np.mean(plain) - 1.0) < 0.15, plain


def test_strength_scatter_lowers_strength_weakest_link():
    """Weak bonds fail first and load their neighbours: the mean strength falls
    with the coefficient of variation (Weibull weakest link), per packing."""
    drops = {cov: [-change("peak_stress_mpa", 0, effect("strength_scatter", cov=cov), k)
                   for k in range(3)] for cov in (0.2, 0.5)}
    assert np.mean(drops[0.5]) > 0.1, drops
    assert np.mean(drops[0.5]) > np.mean(drops[0.2]), drops
    assert sum(d > 0 for d in drops[0.5]) >= 2, drops


def test_strength_scatter_starts_cracking_earlier():
    """Weak bonds break first, long before the specimen fails: the crack
    initiation stress falls further than the peak, in every packing."""
    eff = effect("strength_scatter", cov=0.5)
    for k in range(3):
        base, scattered = ucs(0, (), k)[0], ucs(0, eff, k)[0]
        share = [r["crack_initiation_stress_mpa"] / r["peak_stress_mpa"]
                 for r in (base, scattered)]
        assert share[1] < 0.7 * share[0], (k, share)
