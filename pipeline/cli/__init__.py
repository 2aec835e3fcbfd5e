"""`python -m pipeline <command>` (also the `dem-study` console script).

Every command takes --json: the last line printed is then one JSON object with
the command's result. Bad input exits with code 2 and one line naming the field.
"""
import logging
import sys

from pipeline.cli.common import InputError, Parser
from pipeline.cli.loop import compare_cmd, diagnose_cmd, improve_cmd, plot_cmd, synthesize_cmd
from pipeline.cli.study import calibrate_cmd, effects_cmd, run_cmd, test_one_cmd

log = logging.getLogger("pipeline")


def _study_command(sub, name, help, results_out=True):
    """A subcommand on a study script, with the options every such command has."""
    cmd = sub.add_parser(name, help=help)
    cmd.add_argument("study")
    cmd.add_argument("--resolution", help="tiny, quick or paper (default: the study's)")
    cmd.add_argument("--workers", type=int, help="local worker processes (default 2)")
    cmd.add_argument("--scheduler", help="address of an existing dask scheduler "
                     "(or set DEM_SCHEDULER)")
    if results_out:
        cmd.add_argument("--out", help="results folder (default results/)")
    cmd.add_argument("--json", action="store_true")
    return cmd


def build_parser():
    p = Parser(prog="dem-study", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)
    run = _study_command(sub, "run", "run a parameter study")
    run.add_argument("--no-progress", action="store_true", help="no progress line")
    run.add_argument("--no-calibration", action="store_true",
                     help="sweep the material as written, even if the study names "
                     "calibration data")
    run.set_defaults(func=run_cmd)
    cal = _study_command(sub, "calibrate", "calibrate a study's material on its lab data "
                         "(saved, then used by run)")
    cal.add_argument("--force", action="store_true", help="recalibrate even if a saved "
                     "calibration from the same inputs exists")
    cal.set_defaults(func=calibrate_cmd)
    cmp_ = sub.add_parser("compare", help="model versus measurements: residuals, z-scores, "
                          "metrics and a where-it-fails figure")
    cmp_.add_argument("results", help="a study's netCDF")
    cmp_.add_argument("--measurements", required=True, help="measurements CSV")
    cmp_.add_argument("--default-std", type=float, default=0.05,
                      help="relative std for rows without one (default 0.05)")
    cmp_.add_argument("--out", help="folder (default: compare/ beside the netCDF)")
    cmp_.add_argument("--json", action="store_true")
    cmp_.set_defaults(func=compare_cmd)
    syn = _study_command(sub, "synthesize", "measurements made by the model with a hidden "
                         "effect and noise", results_out=False)
    syn.add_argument("--effect", help="hidden effect (default: none)")
    syn.add_argument("--param", action="append", help="effect parameter NAME=VALUE")
    syn.add_argument("--noise", type=float, default=0.03, help="relative noise (default 0.03)")
    syn.add_argument("--seed", type=int, default=0)
    syn.add_argument("--out", required=True, help="measurements CSV to write")
    syn.add_argument("--angles", help="measure at these angles only [deg], e.g. 0,30,60,90 "
                     "(default: the study's)")
    syn.add_argument("--confinements", help="measure at these confinements only [MPa]")
    syn.add_argument("--tests", help="measure these tests only, e.g. ucs,brazilian")
    syn.add_argument("--workdir", help="results folder (default results/)")
    syn.add_argument("--no-progress", action="store_true")
    syn.set_defaults(func=synthesize_cmd)
    dia = _study_command(sub, "diagnose", "which physical effect is missing: rank the "
                         "effects library against the measurements")
    dia.add_argument("--measurements", required=True)
    dia.add_argument("--effects", help="comma-separated candidates (default: all)")
    dia.set_defaults(func=diagnose_cmd)
    imp = _study_command(sub, "improve", "add an effect, fit it with the calibration "
                         "knobs, re-run, and show the error before and after")
    imp.add_argument("--measurements", required=True)
    imp.add_argument("--effect", required=True)
    imp.set_defaults(func=improve_cmd)
    plot = sub.add_parser("plot", help="anisotropy curves, table and stress-strain figures "
                          "of a study's netCDF")
    plot.add_argument("results")
    plot.add_argument("--out", help="folder for the figures (default: beside the file)")
    plot.add_argument("--against", action="append", metavar="OTHER.nc",
                      help="also draw anisotropy_comparison.png: this study's curves over "
                           "the other's (e.g. another resolution); repeatable")
    plot.add_argument("--json", action="store_true")
    plot.set_defaults(func=plot_cmd)
    eff = sub.add_parser("effects", help="list the effects library: physics, parameters "
                         "(units, bounds, off-values) and references")
    eff.add_argument("--json", action="store_true")
    eff.set_defaults(func=effects_cmd)
    one = sub.add_parser("test-one", help="run one virtual test and print its properties")
    one.add_argument("--test", required=True, help="ucs, triaxial or brazilian")
    one.add_argument("--angle", required=True, type=float, help="layering angle [deg], 0-90")
    one.add_argument("--confinement", type=float, default=0.0, help="sigma_3 [MPa]")
    one.add_argument("--packing", type=int, default=0, help="packing (arrangement) index")
    one.add_argument("--resolution", default="quick", help="tiny, quick or paper")
    one.add_argument("--figure", help="write the failure / stress-strain figure (PNG)")
    one.add_argument("--json", action="store_true")
    one.set_defaults(func=test_one_cmd)
    return p


def main(argv=None):
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except InputError as err:
        sys.stderr.write(f"error: {err}\n")
        return 2
