"""Which packings a study's points run on.

A packing is an arrangement of discs, fixed by its seed; the layering is
laid over it at the point's angle.
"""
import zlib

from pipeline.spec.points import SLENDERNESS

# "shared": packing k is the same arrangement at every point, so the points'
# packing errors correlate and cancel in curves over angle; "per_point": each
# point has packings of its own, as a lab's cores are independent
PACKING_LAYOUTS = ("shared", "per_point")
# a point's own packings are seeds seed + POINT_STRIDE x (1 + its code) + k;
# packings (<= 1000) and the offsets of unseen specimen sets stay below the
# stride, so no two points' seeds overlap unless their codes do (one pair in
# about 2^21 / points^2 designs)
POINT_STRIDE = 10_000
POINT_CODES = 2 ** 20


def point_seed_offset(test, angle, confinement, slenderness=SLENDERNESS):
    """What a point adds to the study's seed when every point has packings of
    its own: fixed by the point alone, so a point off the study's grid (a
    lab's, or a specimen of other than the standard slenderness) gets its
    own packings too."""
    name = f"{test}|{float(angle):g}|{float(confinement):g}"
    if slenderness != SLENDERNESS:
        name += f"|{float(slenderness):g}"
    code = zlib.crc32(name.encode()) % POINT_CODES
    return POINT_STRIDE * (1 + code)


def check_layout(layout, field="packing_layout"):
    if layout not in PACKING_LAYOUTS:
        raise ValueError(f"{field} = {layout!r} is not one of {', '.join(PACKING_LAYOUTS)}")
    return layout
