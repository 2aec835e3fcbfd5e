"""Quartz schist of the Kouh Nimeh copper mine (the seed paper, Tables 1-3).

Mica and quartz bands at layering angles 0-90 deg; UCS, biaxial at 2 / 4 / 6 MPa
and Brazilian tests; three particle packings. The microparameters are the
paper's Table 3 as published: the starting point for a calibration on the 0 deg
lab tests (Tables 1-2), whose result the sweep uses.
"""
from pipeline.materials import PAPER_TABLE3

STUDY = dict(
    name="quartz_schist",
    description="Aftabi et al. (2023) quartz schist, Table 3 microparameters",
    material=PAPER_TABLE3,
    angles_deg=[0, 15, 30, 45, 60, 75, 90],
    confinements_mpa=[0, 2, 4, 6],
    packings=3,
    tests=["ucs", "triaxial", "brazilian"],
    resolution="quick",
    mica_thickness_mm=6.0,
    quartz_thickness_mm=6.0,
    # One virtual test's strength is chaotic: any small change (speed, timestep)
    # moves it by about 6 % (std over tests) as the crack paths change, more for a
    # Brazilian disc. Against that, twice the speeds the study used before (UCS and
    # Brazilian 0.01, biaxial 0.04 m/s), with the engine's timestep made a quarter
    # longer at the same time (model fj2d-3), shifts the quick model's strengths by
    # +3.4 +- 2.0 % (UCS), +4.7 +- 0.9 % (2 MPa), +2.0 +- 1.0 % (6 MPa) and
    # +5 +- 7 % (Brazilian), 12 tests each (4 angles x 3 packings), no angle trend
    # beyond the scatter; the calibration absorbs the shift, and every test takes
    # under half the steps (results/quartz_schist/loading_rate_quick.csv)
    platen_speed=dict(ucs=0.02, triaxial=0.08, brazilian=0.02),
    # flat platens on 0.4-0.6 mm discs rest on one or two of them, which crush
    # first: 12 of the 21 paper-size discs broke at a platen, 3 with the ISRM jaws
    brazilian_jaws="curved",
    calibration=dict(
        # the sweep's 0 deg values are means over its three packings, and one test
        # is chaotic: at knobs 0.1 % apart one packing's UCS moved by 8 %, which no
        # optimiser fits within 5 % (one packing ended at +8.0 %); the mean of three
        # moves about 1 / sqrt(3) as much
        measurements="quartz_schist/lab_0deg.csv", angle_deg=0, packings=3,
        # a first guess from the optimiser's earlier runs: Table 3's moduli give E
        # near 1 GPa, its low residual friction a UCS only 7 times the Brazilian
        # strength (the lab's is 9), and bond friction angles above about 30 deg
        # saturate the envelope slope (phi near 57 deg, the lab's is 53)
        start=dict(emod_scale=26.8, strength_scale=2.775, friction_scale=1.938,
                   friction_angle_scale=1.575, cohesion_scale=0.9413,
                   bonded_fraction_scale=1.05),
    ),
)
