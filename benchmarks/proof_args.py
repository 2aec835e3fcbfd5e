"""The command line the loop's proofs share: a study, its resolution, the
measured design (a subset of its grid) and where results go."""
import argparse

from pipeline.calibrate.saved import ensure_calibrated
from pipeline.spec.layout import PACKING_LAYOUTS
from pipeline.spec.study import load_study
from pipeline.workflow.study import output_dir


def floats(text):
    return [float(v) for v in text.split(",")]


def parser(doc, angles, confinements, tests, packings, design=True):
    ap = argparse.ArgumentParser(description=doc,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("study", nargs="?", default="studies/quartz_schist.py")
    ap.add_argument("--resolution", default="quick")
    if design:
        ap.add_argument("--angles", type=floats, default=angles)
        ap.add_argument("--confinements", type=floats, default=confinements)
        ap.add_argument("--tests", default=tests)
    ap.add_argument("--packings", type=int, default=packings)
    ap.add_argument("--noise", type=float, default=0.03)
    ap.add_argument("--out", help="results folder (default results/)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--packing-layout", choices=PACKING_LAYOUTS,
                    help="the model's packings at the measured points (default per_point, "
                    "each point its own as a lab's cores are; shared where the measurements "
                    "are the model's own packing means)")
    return ap


def calibrated_model(args, design, base, client):
    """The design on its calibrated material (loaded, or run on ``client``),
    its packings in the layout asked for (default: per point)."""
    return design.with_material(
        ensure_calibrated(design, base, lambda: client)["material"]).with_packing_layout(
        args.packing_layout or "per_point")


def design_of(args):
    """(study, design, results folder) of parsed arguments."""
    study = load_study(args.study, args.resolution)
    design = study.subset(args.angles, args.confinements, args.tests.split(","),
                          args.packings)
    return study, design, output_dir(study, args.out)
