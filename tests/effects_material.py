"""A small layered rock for the effects tests."""
MATERIAL = dict(
    mica_mica=dict(emod_gpa=30.0, kratio=2.0, tensile_strength_mpa=10.0, cohesion_mpa=50.0,
                   friction_angle_deg=30.0, friction=0.5, bonded_fraction=0.9),
    quartz_quartz=dict(emod_gpa=40.0, kratio=2.0, tensile_strength_mpa=10.0,
                       cohesion_mpa=50.0, friction_angle_deg=30.0, friction=0.5,
                       bonded_fraction=0.9),
    mica_quartz=dict(normal_stiffness_gpa_per_m=6e4, shear_stiffness_gpa_per_m=3e4,
                     tensile_strength_mpa=10.0, cohesion_mpa=30.0, friction_angle_deg=30.0,
                     friction=0.5, bonded_fraction=0.9),
    installation_gap_ratio=0.1)
