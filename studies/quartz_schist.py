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
    # the confinement steadies the biaxial test: at quick, 4x the UCS speed moves its
    # peak by +1.4 % (6 MPa) and +2.0 % (2 MPa), within the packing scatter (3-5 %),
    # and quarters its steps; the UCS peak rises 5 % at 2x. At paper resolution the
    # finer model is more rate-sensitive: the 2 MPa peak moves +2.4 % at 2x and
    # +4.3 % at 4x (2 packings; benchmarks/loading_rate.py --resolution paper)
    platen_speed=dict(ucs=0.01, triaxial=0.04, brazilian=0.01),
    # flat platens on 0.4-0.6 mm discs rest on one or two of them, which crush
    # first: 12 of the 21 paper-size discs broke at a platen, 3 with the ISRM jaws
    brazilian_jaws="curved",
    calibration=dict(
        measurements="quartz_schist/lab_0deg.csv", angle_deg=0, packings=1,
        # one disc's strength scatters by a third between packings; discs are cheap
        brazilian_packings=3,
        # a first guess from the optimiser's earlier runs: Table 3's moduli give E
        # near 1 GPa, its low residual friction a UCS only 7 times the Brazilian
        # strength (the lab's is 9), and bond friction angles above about 30 deg
        # saturate the envelope slope (phi near 57 deg, the lab's is 53)
        start=dict(emod_scale=26.8, strength_scale=2.775, friction_scale=1.938,
                   friction_angle_scale=1.575, cohesion_scale=0.9413,
                   bonded_fraction_scale=1.05),
    ),
)
