"""Three angles, two packings, tiny discs: the diagnosis loop in the default suite."""
ROCK = dict(emod_gpa=30.0, kratio=2.0, tensile_strength_mpa=10.0, cohesion_mpa=50.0,
            friction_angle_deg=30.0, friction=0.5, bonded_fraction=0.9)
# the band boundary, per unit area: about the compliance a 30 GPa contact had at
# the tiny resolution's 2 mm discs
INTERFACE = dict(normal_stiffness_gpa_per_m=6e4, shear_stiffness_gpa_per_m=3e4,
                 tensile_strength_mpa=10.0, cohesion_mpa=30.0, friction_angle_deg=30.0,
                 friction=0.5, bonded_fraction=0.9)
STUDY = dict(
    name="diag_tiny",
    material=dict(mica_mica=ROCK, quartz_quartz=dict(ROCK, emod_gpa=40.0),
                  mica_quartz=INTERFACE, installation_gap_ratio=0.1),
    angles_deg=[0, 45, 90], confinements_mpa=[0, 4], packings=2,
    tests=["ucs", "triaxial", "brazilian"], resolution="tiny", platen_speed=0.05,
    mica_thickness_mm=12.0, quartz_thickness_mm=12.0)
