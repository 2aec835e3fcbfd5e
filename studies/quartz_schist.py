"""Quartz schist of the Kouh Nimeh copper mine (the seed paper, Tables 1-3).

Mica and quartz bands at layering angles 0-90 deg; UCS, biaxial at 2 / 4 / 6 MPa
and Brazilian tests; three particle packings. The microparameters are the
paper's Table 3 as published: the starting point for a calibration on the 0 deg
lab tests (Tables 1-2), whose result the sweep uses.
"""
from pipeline.spec.microparameters import PAPER_TABLE3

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
    # quasi-static: halving it moves the paired mean peak of every test type by
    # under 2 % (docs/modelling.md, Loading); one speed, so that the UCS and the
    # biaxial peaks that share an envelope carry the same (small) rate bias
    platen_speed=0.02,
    # flat platens on 0.4-0.6 mm discs rest on one or two of them, which crush
    # first: 12 of the 21 paper-size discs broke at a platen, 3 with the ISRM jaws
    brazilian_jaws="curved",
    references="Aftabi, M., Fatehi Marji, M., Yarahmadi Bafghi, A.R., Abdollahipour, A. "
               "(2023). Using the discrete element method to model the anisotropic behaviour "
               "of quartz schist. Rudarsko-geolosko-naftni zbornik 38(5). "
               "doi:10.17794/rgn.2023.5-4",
    calibration=dict(
        # the sweep's 0 deg values are means over its three packings, and one test
        # is chaotic: at knobs 0.1 % apart one packing's UCS moved by 8 %, which no
        # optimiser fits within 5 %; the mean of three moves about 1 / sqrt(3) as much
        measurements="quartz_schist/lab_0deg.csv", angle_deg=0, packings=3,
        # a first guess near the optimum: Table 3's moduli give E
        # near 1 GPa, its low residual friction a UCS only 7 times the Brazilian
        # strength (the lab's is 9), and bond friction angles above about 30 deg
        # saturate the envelope slope (phi near 57 deg, the lab's is 53)
        start=dict(emod_scale=26.8, strength_scale=2.775, friction_scale=1.938,
                   friction_angle_scale=1.575, cohesion_scale=0.9413,
                   bonded_fraction_scale=1.05),
        # the paper's own PFC2D calibration (its Table 4), shown beside ours
        reference_values=dict(paper_pfc2d=dict(ucs=57.5, youngs_modulus=32.3, cohesion=10.54,
                                               friction_angle=53.8, tensile_strength=6.77)),
    ),
)
