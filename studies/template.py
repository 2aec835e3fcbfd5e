"""A study of your own rock: copy this file, change the numbers, and run

    python -m pipeline run studies/my_rock.py --resolution quick

Every field, its units, default and allowed range is in docs/study-format.md. Results go
to results/<name>/ of this project (beside the studies/ folder this file sits in).

The engine models a rock of two phases in bands. Its labels are `mica` (the softer,
foliation-forming phase) and `quartz` (the harder one); map your rock's phases onto them
(e.g. a phyllite's phyllosilicate and quartz-feldspar bands, a shale's clay and silt
laminae): the names are labels, the physics is in the numbers. There are three contact
families: inside each band (`mica_mica`, `quartz_quartz`) and across a band boundary
(`mica_quartz`). The band boundary is an interface: its stiffness is per unit area of
interface (GPa/m), so it stays what it is when the particles are made finer.
"""
# bond microparameters, in MPa and degrees
BONDS = dict(
    tensile_strength_mpa=12.0,  # bond tensile strength
    cohesion_mpa=60.0,          # bond cohesion
    friction_angle_deg=30.0,    # bond friction angle
    friction=0.5,               # residual friction coefficient once broken
    bonded_fraction=0.9,        # share of contacts bonded at genesis
)
BAND = dict(BONDS,
            emod_gpa=40.0,      # flat-joint effective modulus E*
            kratio=2.0)         # normal / shear stiffness

STUDY = dict(
    name="my_rock",
    description="two-phase layered rock, microparameters to be calibrated",
    material=dict(
        mica_mica=dict(BAND, emod_gpa=30.0),
        quartz_quartz=dict(BAND, emod_gpa=50.0),
        # the band boundary: usually the weakest family. Its stiffness per unit area
        # [GPa/m] is in series with the discs on either side (E*/R each, here 30-50 GPa
        # per mm: the interface is about as compliant as half a disc);
        # float("inf") welds the bands with no compliance of their own
        mica_quartz=dict(BONDS, tensile_strength_mpa=6.0, cohesion_mpa=30.0,
                         normal_stiffness_gpa_per_m=5e4, shear_stiffness_gpa_per_m=2.5e4),
        installation_gap_ratio=0.1,
    ),
    angles_deg=[0, 15, 30, 45, 60, 75, 90],
    confinements_mpa=[0, 2, 4, 6],
    packings=3,
    tests=["ucs", "triaxial", "brazilian"],
    resolution="quick",
    mica_thickness_mm=6.0,
    quartz_thickness_mm=6.0,
    # sigma_3 of the triaxial test: a "membrane" (the sides may bulge and slide along
    # the layers, as in a triaxial cell) or rigid servo "walls"
    lateral_boundary="membrane",
    # who made the results and what to cite, written into the netCDF (CF attributes)
    institution="",
    references="",
    # to calibrate on your lab tests at one angle first, name them (format in
    # docs/study-format.md) and the sweep then uses the calibrated material:
    # calibration=dict(measurements="my_rock/lab_0deg.csv", angle_deg=0, packings=3),
)
