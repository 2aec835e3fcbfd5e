"""The named tuples of arrays the kernels take, one per kind of state.

Numba passes a named tuple's arrays as it would separate arguments, so a
kernel signature names a handful of groups instead of dozens of arrays at no
measurable cost per step. Arrays are shared, not copied: a kernel that
writes ``discs.force`` writes the Simulation's force array.
"""
from collections import namedtuple

# the discs' state; ``ref_pos`` holds the positions at the last candidate-list build
Discs = namedtuple("Discs", "pos vel rot spin rad mass inertia force moment ref_pos")
# the persistent flat-joint table (dem_core.flat_joints.FlatJoints)
Bonds = namedtuple("Bonds", "i j g0 th0 rbar kn ks sigb cb tanphi mu family state fs "
                            "active kind jn gf dmg")
# candidate pairs of linear frictional contacts
Linear = namedtuple("Linear", "i j kn ks mu fs")
# rigid walls (dem_core.walls.Walls) with their candidate discs and servo state
WallArrays = namedtuple("WallArrays", "p n v r kn ks mu fs start disc ref force ncontact "
                                      "mode target len_a len_b len_fixed vmax ierr")
# the pressure-loaded lateral boundary (kernels.membrane): a 1-element
# pressure [Pa] (0: none), the platens' wall indices, per-strip scratch and
# the outputs (mean width [m], force per side [N/m])
Membrane = namedtuple("Membrane", "pressure bottom top left right reach_l reach_r state")
# the crack log: float fields, integer fields, and the count in a 1-element array
Cracks = namedtuple("Cracks", "f i n")
# the scalars of one cycle call
Controls = namedtuple("Controls", "step0 time0 dt damping half_skin2 max_step2 "
                                  "delete_gap_ratio servo_gain servo_integral_steps "
                                  "crack_margin")
