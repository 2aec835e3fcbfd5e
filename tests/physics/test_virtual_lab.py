"""The virtual laboratory against elasticity bounds, the confinement servo and
the strength ordering; quasi-staticity of the default loading (slow)."""
import numpy as np
import pytest

from dem_core import genesis
from dem_core.lab import Loading, biaxial, brazilian, ucs
from dem_core.specimen import Layering, build_specimen
from helpers import GPa, MPa, UNBREAKABLE, material
from pipeline.run.properties import poisson_ratio, tangent_modulus

TINY = (1.6e-3, 2.4e-3)


@pytest.fixture(scope="module")
def rectangle():
    return genesis.rectangle(0.054, 0.108, *TINY, seed=1)


def strong_rock(**kw):
    base = dict(emod=30 * GPa, kratio=2.0, tensile_strength=10 * MPa, cohesion=50 * MPa,
                friction_angle_deg=30.0, friction=0.5, bonded_fraction=0.9,
                installation_gap_ratio=0.1)
    base.update(kw)
    return material(**base)


@pytest.mark.parametrize("kratio", [1.0, 2.0, 3.0])
def test_elastic_modulus_and_poisson_in_the_packing_range(rectangle, kratio):
    """Random disc packings give E = (0.6-1.1) E* (Potyondy & Cundall 2004), below the
    affine hexagonal bound 2 sqrt(3) E* (k+1)/(3k+1); nu follows the affine
    (k-1)/(3k+1) and rises with k. Neither depends on the loading speed."""
    mat = material(kratio=kratio, installation_gap_ratio=0.1, **UNBREAKABLE)
    moduli = []
    for speed in (0.01, 0.005):
        r = ucs(build_specimen(rectangle, mat, Layering(0.0)), 0.0,
                Loading(platen_speed=speed, strain_limit=5e-4, elastic_speedup=1.0))
        assert len(r.cracks["mode"]) == 0
        moduli.append((tangent_modulus(r.history), poisson_ratio(r.history)))
        # elastic and uniform: the platens and sides see what the central gauge sees
        assert poisson_ratio(r.history, lateral="lateral_strain",
                             axial="axial_strain") == pytest.approx(moduli[-1][1], abs=0.03)
        assert tangent_modulus(r.history, strain="axial_strain") == pytest.approx(
            moduli[-1][0], rel=0.05)
    (e1, nu1), (e2, nu2) = moduli
    affine_e = 2 * np.sqrt(3) * (kratio + 1) / (3 * kratio + 1)
    assert 0.6 < e1 / (30 * GPa) < min(1.1, affine_e)
    assert nu1 == pytest.approx((kratio - 1) / (3 * kratio + 1), abs=0.06)
    assert e2 == pytest.approx(e1, rel=0.005) and nu2 == pytest.approx(nu1, abs=0.005)


def test_biaxial_holds_the_confinement_within_2_percent(rectangle):
    r = biaxial(build_specimen(rectangle, strong_rock(), Layering(30.0)), 30.0, 4 * MPa,
                Loading(platen_speed=0.02))
    assert r.stop_reason == "post_peak"
    assert r.info["confinement_error_to_peak"] < 0.02
    assert r.info["confinement_held"]


def test_brazilian_strength_is_2f_over_pi_d(rectangle):
    pk = genesis.disc(0.054, *TINY, seed=1)
    r = brazilian(build_specimen(pk, strong_rock(), Layering(0.0)), 0.0, pk.width)
    assert r.stop_reason == "post_peak"
    force = 0.5 * (r.history["top_stress"] + r.history["bottom_stress"]) * 0.5 * np.pi * pk.width
    k = r.peak_index
    assert r.peak_stress == pytest.approx(2 * force[k] / (np.pi * pk.width), rel=1e-12)
    # flat platens on a disc: tensile cracking dominates
    assert np.mean(r.cracks["mode"] == 1) > 0.5


def test_isrm_jaws_spread_the_load_over_more_rim_discs():
    """Half-way to the peak, a flat platen rests on the one or two rim discs
    that stand out; the ISRM jaw has seated on several. The Brazilian strength
    is still 2 F / (pi D)."""
    pk = genesis.disc(0.054, *TINY, seed=1)
    touching = {}
    for jaws in ("flat", "curved"):
        r = brazilian(build_specimen(pk, strong_rock(), Layering(0.0)), 0.0, pk.width,
                      jaws=jaws)
        assert r.stop_reason == "post_peak"
        force = (0.5 * (r.history["top_stress"] + r.history["bottom_stress"])
                 * 0.5 * np.pi * pk.width)
        assert r.peak_stress == pytest.approx(2 * force[r.peak_index] / (np.pi * pk.width),
                                              rel=1e-12)
        touching[jaws] = r.info["platen_contacts_at_half_peak"]
    assert touching["curved"] > touching["flat"], touching


def test_unknown_jaws_are_refused(rectangle):
    pk = genesis.disc(0.054, *TINY, seed=1)
    with pytest.raises(ValueError, match="jaws = 'round' is not one of flat, curved"):
        brazilian(build_specimen(pk, strong_rock(), Layering(0.0)), 0.0, pk.width,
                  jaws="round")


def test_brazilian_counts_only_central_cracks_as_the_split():
    from dem_core.lab.brazilian import central_cracks

    class Log:
        def cracks(self):
            return dict(x=np.array([0.0, 0.01, 0.026, 0.0]),
                        y=np.array([0.0, 0.0, 0.0, -0.026]), step=np.array([5, 9, 3, 4]))
    assert central_cracks(Log(), (0.0, 0.0), 0.25 * 0.054) == 2
    assert central_cracks(Log(), (0.0, 0.0), 0.25 * 0.054, until_step=8) == 1


def _peak(pk, angle, confinement, speed=0.02):
    sim = build_specimen(pk, strong_rock(), Layering(angle))
    if confinement == 0:
        return ucs(sim, angle, Loading(platen_speed=speed)).peak_stress
    return biaxial(sim, angle, confinement * MPa, Loading(platen_speed=speed)).peak_stress


@pytest.mark.parametrize("angle", [0.0, 90.0])
def test_peak_rises_with_confinement(rectangle, angle):
    peaks = [_peak(rectangle, angle, c) for c in (0.0, 6.0)]
    assert peaks[1] > peaks[0] + 6 * MPa          # at least sigma_3 more


@pytest.mark.slow
@pytest.mark.parametrize("angle", [0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0])
def test_peak_rises_with_confinement_at_every_angle(rectangle, angle):
    peaks = [_peak(rectangle, angle, c) for c in (0.0, 2.0, 4.0, 6.0)]
    assert all(b > a for a, b in zip(peaks, peaks[1:])), peaks


@pytest.mark.slow
# the default speed is not quasi-static on these packings: halving it moved the
# mean peak by 4.5 % (32.7 against 31.3 MPa); the loading has yet to be made so, and
# the mark goes with it (strict)
@pytest.mark.xfail(reason="the default loading is rate-biased", strict=True)
def test_default_loading_is_quasi_static():
    """Halving the default platen speed changes the peak by < 3 % and E by < 2 %
    (mean over three quick-resolution packings)."""
    default = Loading().platen_speed
    out = {}
    for speed in (default, 0.5 * default):
        peaks, moduli = [], []
        for seed in (1, 2, 3):
            pk = genesis.rectangle(0.054, 0.108, 0.8e-3, 1.2e-3, seed=seed)
            r = ucs(build_specimen(pk, strong_rock(), Layering(0.0)), 0.0,
                    Loading(platen_speed=speed))
            peaks.append(r.peak_stress)
            moduli.append(tangent_modulus(r.history))
        out[speed] = (np.mean(peaks), np.mean(moduli))
    (p1, e1), (p2, e2) = out[default], out[0.5 * default]
    assert abs(p1 - p2) / p2 < 0.03, (p1, p2)
    assert abs(e1 - e2) / e2 < 0.02, (e1, e2)


def test_platen_speed_schedule():
    from dem_core.lab.loading import platen_speed
    load = Loading(platen_speed=0.01, elastic_speedup=4.0, ramp_steps=1000)
    assert platen_speed(load, 500, None) == pytest.approx(0.02)      # ramping up
    assert platen_speed(load, 5000, None) == pytest.approx(0.04)     # elastic stage
    assert platen_speed(load, 5500, 5000) == pytest.approx(0.025)    # slowing down
    assert platen_speed(load, 9000, 5000) == pytest.approx(0.01)     # loading speed
    assert platen_speed(load, 300, 200) == pytest.approx(0.01)       # cracks during the ramp


@pytest.mark.slow
def test_a_crushed_platen_contact_does_not_end_the_paper_size_brazilian():
    """Regression: with 0.4-0.6 mm discs the particle under a flat platen
    crushed at a few percent of the splitting load and that small drop ended
    the test (sigma_t 0.25 MPa against 6.6 at quick); with the central-crack
    rule the disc is loaded on to its split. Flat platens, where the guard
    matters most (the study's ISRM jaws spread the contact as well), on the
    saved quick calibration."""
    import dataclasses
    from pathlib import Path
    from pipeline.calibrate.saved import load_saved
    from pipeline.spec.microparameters import to_material
    from pipeline.spec.study import load_study
    from dem_core.model import Model
    from pipeline.run.experiment import run
    root = Path(__file__).resolve().parents[2]
    study = load_study(root / "studies" / "quartz_schist.py", "quick")
    saved = load_saved(study, root / "results" / "quartz_schist")
    assert saved is not None, "the saved quick calibration is missing or stale"
    mat = to_material(saved["material"])
    strengths = {}
    for res in ("quick", "paper"):
        spec = study.with_resolution(res).spec("brazilian", 0.0, 0.0, 0)
        rec, r = run(dataclasses.replace(spec, brazilian_jaws="flat"), Model.of(mat))
        assert rec["stop_reason"] == "post_peak"
        strengths[res] = rec["tensile_strength_mpa"]
    assert strengths["paper"] > 0.5 * strengths["quick"], strengths
