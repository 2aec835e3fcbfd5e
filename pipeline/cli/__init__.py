"""`python -m pipeline <command>` (also the `dem-study` console script).

Every command takes --json: stdout is then one JSON object with the command's
result and nothing else (messages and progress go to stderr). Bad input exits
with code 2 and one line naming the field.
"""
import logging
import sys

from dem_core import MODEL_VERSION, __version__ as ENGINE_VERSION
from pipeline import __version__
from pipeline.cli.cache import cache_cmd
from pipeline.cli.common import InputError, Parser
from pipeline.cli.loop import compare_cmd, diagnose_cmd, improve_cmd, plot_cmd, synthesize_cmd
from pipeline.calibrate.holdout import HOLDOUT_RANGE
from pipeline.cli.study import calibrate_cmd, effects_cmd, run_cmd, test_one_cmd
from pipeline.loop.profile import PROBES
from pipeline.loop.refine import EVALS as SEARCH_RUNS, POLISH
from pipeline.spec.layout import PACKING_LAYOUTS
from pipeline.spec.points import SLENDERNESS, SLENDERNESS_RANGE

STUDY_HELP = "study script: a Python file that defines STUDY (docs/study-format.md)"
JSON_HELP = "print the result as one JSON object on stdout, and nothing else there"
MEASUREMENTS_HELP = ("measurements CSV: test, angle_deg, confinement_mpa, quantity, value, "
                     "std, slenderness (docs/study-format.md)")
ACCEPT_MISFIT_HELP = ("go on with a calibration that missed the lab by more than its "
                      "tolerance (its misfit is then part of what the diagnosis sees)")
NO_CALIBRATION_HELP = ("compare the measurements alone; by default the calibration's own lab "
                       "rows join where the measurements do not measure those points, to hold "
                       "the knobs")
LAYOUT_HELP = ("the model's packings at the measured points: per_point (default: each point "
               "its own, as a lab's cores are independent) or shared (the same packings at "
               "every point, as the study's sweep runs)")
PACKINGS_HELP = ("the model's packings per measured point, 1-1000 (default: the study's "
                 "`packings`); more narrow the model's part of every residual's sigma, "
                 "which the diagnosis' plan weighs against more specimens")
RESULTS_HELP = ("results folder (default: results/ of the project whose studies/ folder "
                "holds the study, else results/ beside the study file)")


def _study_command(sub, name, help, results_out=True):
    """A subcommand on a study script, with the options every such command has."""
    cmd = sub.add_parser(name, help=help)
    cmd.add_argument("study", help=STUDY_HELP)
    cmd.add_argument("--resolution", help="tiny, quick or paper (default: the study's)")
    cmd.add_argument("--workers", type=int, help="local worker processes (default 2)")
    cmd.add_argument("--scheduler", help="address of an existing dask scheduler "
                     "(or set DEM_SCHEDULER)")
    if results_out:
        cmd.add_argument("--out", help=RESULTS_HELP)
    cmd.add_argument("--json", action="store_true", help=JSON_HELP)
    return cmd


def build_parser():
    p = Parser(prog="dem-study", description=__doc__)
    p.add_argument("--version", action="version", version=f"dem-study {__version__} "
                   f"(engine {ENGINE_VERSION}, model {MODEL_VERSION})")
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
    cal.add_argument("--holdout", type=int, default=0, metavar="N",
                     help="then run the calibrated material on N packings it was not fitted "
                     f"on and give each quantity with its standard error ({HOLDOUT_RANGE[0]}-"
                     f"{HOLDOUT_RANGE[1]}; recorded in the saved calibration and "
                     "calibration_<resolution>_holdout.csv)")
    cal.set_defaults(func=calibrate_cmd)
    cmp_ = sub.add_parser("compare", help="model versus measurements: residuals, z-scores, "
                          "metrics and a where-it-fails figure")
    cmp_.add_argument("results", help="a study's netCDF")
    cmp_.add_argument("--measurements", required=True, help=MEASUREMENTS_HELP)
    cmp_.add_argument("--default-std", type=float, default=0.05,
                      help="relative std for rows without one, in (0, 1] (default 0.05)")
    cmp_.add_argument("--out", help="folder (default: compare/ beside the netCDF)")
    cmp_.add_argument("--json", action="store_true", help=JSON_HELP)
    cmp_.set_defaults(func=compare_cmd)
    syn = _study_command(sub, "synthesize", "measurements made by the model with a hidden "
                         "effect and noise", results_out=False)
    syn.add_argument("--effect", help="hidden effect, one of `dem-study effects` "
                     "(default: none)")
    syn.add_argument("--param", action="append", help="effect parameter NAME=VALUE")
    syn.add_argument("--noise", type=float, default=0.03,
                     help="relative noise, in [0, 1] (default 0.03)")
    syn.add_argument("--seed", type=int, default=0, help="noise seed, >= 0 (default 0)")
    syn.add_argument("--out", required=True, help="measurements CSV to write")
    syn.add_argument("--angles", help="measure at these angles only [deg], e.g. 0,30,60,90 "
                     "(default: the study's)")
    syn.add_argument("--confinements", help="measure at these confinements only [MPa]")
    syn.add_argument("--tests", help="measure these tests only, e.g. ucs,brazilian")
    syn.add_argument("--specimens", type=int, help="one row per specimen, this many per "
                     "point, on packings the model has never seen, as a lab measures "
                     "(default: the packing means of the study's own packings)")
    syn.add_argument("--ucs-slenderness", help="also UCS tests on specimens of these height / "
                     f"width ratios at every angle, e.g. 1 (in [{SLENDERNESS_RANGE[0]:g}, "
                     f"{SLENDERNESS_RANGE[1]:g}]; the standard specimen is {SLENDERNESS:g})")
    syn.add_argument("--workdir", help=RESULTS_HELP)
    syn.add_argument("--no-progress", action="store_true", help="no progress line")
    syn.set_defaults(func=synthesize_cmd)
    dia = _study_command(sub, "diagnose", "which physical effect is missing: rank the "
                         "effects library against the measurements")
    dia.add_argument("--measurements", required=True, help=MEASUREMENTS_HELP)
    dia.add_argument("--effects", help="comma-separated candidates (default: all of "
                     "`dem-study effects`)")
    dia.add_argument("--accept-misfit", action="store_true", help=ACCEPT_MISFIT_HELP)
    dia.add_argument("--packing-layout", choices=PACKING_LAYOUTS, default="per_point",
                     help=LAYOUT_HELP)
    dia.add_argument("--packings", type=int, help=PACKINGS_HELP)
    dia.add_argument("--no-calibration-data", action="store_true", help=NO_CALIBRATION_HELP)
    dia.add_argument("--plan-runs", action="store_true", help="rank the tests to measure "
                     "next from sensitivities run at each candidate test (one packing; "
                     "about 10 virtual tests per candidate) instead of interpolated")
    dia.add_argument("--screen", metavar="RESOLUTION", help="rank every candidate at this "
                     "coarser resolution first (its own calibration), then diagnose only the "
                     "leading ones at the study's; the report says whether the ranking held "
                     "and where the two resolutions' models disagree")
    dia.add_argument("--screen-keep", type=int, default=3, help="candidates confirmed at the "
                     "study's resolution after --screen (default 3)")
    dia.add_argument("--no-progress", action="store_true", help="no progress line")
    dia.set_defaults(func=diagnose_cmd)
    imp = _study_command(sub, "improve", "add an effect, fit it with the calibration "
                         "knobs, re-run, and show the error before and after")
    imp.add_argument("--measurements", required=True, help=MEASUREMENTS_HELP)
    imp.add_argument("--effect", required=True, help="the effect to add, one of "
                     "`dem-study effects` (e.g. the diagnosis' first)")
    imp.add_argument("--accept-misfit", action="store_true", help=ACCEPT_MISFIT_HELP)
    imp.add_argument("--packing-layout", choices=PACKING_LAYOUTS, default="per_point",
                     help=LAYOUT_HELP)
    imp.add_argument("--packings", type=int, help=PACKINGS_HELP)
    imp.add_argument("--no-calibration-data", action="store_true", help=NO_CALIBRATION_HELP)
    imp.add_argument("--profile-probes", type=int, default=PROBES, help="re-runs per side "
                     "(0-4) for the 68 %% profile interval of the effect's first parameter, "
                     f"at 2, 4, 8 ... standard errors from the fit (default {PROBES}; 0: none)")
    imp.add_argument("--search-runs", type=int, default=SEARCH_RUNS, help="re-runs (0-16) "
                     "that search the effect's parameters where the fit on the diagnosis' "
                     f"linear signatures leaves structure beyond the noise, then up to "
                     f"{POLISH - 1} that fit the knobs with the effect held (default "
                     f"{SEARCH_RUNS}; 0: neither)")
    imp.add_argument("--no-progress", action="store_true", help="no progress line")
    imp.set_defaults(func=improve_cmd)
    plot = sub.add_parser("plot", help="anisotropy curves, table and stress-strain figures "
                          "of a study's netCDF")
    plot.add_argument("results", help="a study's netCDF")
    plot.add_argument("--out", help="folder for the figures (default: beside the file)")
    plot.add_argument("--against", action="append", metavar="OTHER.nc",
                      help="also draw anisotropy_comparison.png: this study's curves over "
                           "the other's (e.g. another resolution); repeatable")
    plot.add_argument("--lab", metavar="MEASUREMENTS.csv",
                      help="draw these measured values over the anisotropy curves")
    plot.add_argument("--json", action="store_true", help=JSON_HELP)
    plot.set_defaults(func=plot_cmd)
    eff = sub.add_parser("effects", help="list the effects library: physics, parameters "
                         "(units, bounds, off-values) and references")
    eff.add_argument("--json", action="store_true", help=JSON_HELP)
    eff.set_defaults(func=effects_cmd)
    one = sub.add_parser("test-one", help="run one virtual test and print its properties")
    one.add_argument("--study", help=STUDY_HELP + "; the test runs with its calibrated "
                     "material (if saved), effects and settings (default: the seed paper's "
                     "Table 3 material, uncalibrated, with default settings)")
    one.add_argument("--test", required=True, help="ucs, triaxial or brazilian")
    one.add_argument("--angle", required=True, type=float, help="layering angle [deg], 0-90")
    one.add_argument("--confinement", type=float, default=0.0, help="sigma_3 [MPa]")
    one.add_argument("--packing", type=int, default=0, help="packing (arrangement) index")
    one.add_argument("--slenderness", type=float, default=SLENDERNESS,
                     help=f"height / width of a ucs or triaxial specimen, "
                     f"{SLENDERNESS_RANGE[0]:g}-{SLENDERNESS_RANGE[1]:g} "
                     f"(default {SLENDERNESS:g}, 108 x 54 mm)")
    one.add_argument("--resolution", help="tiny, quick or paper (default: the study's, "
                     "else quick)")
    one.add_argument("--boundary", help="what holds sigma_3 in a triaxial test: walls or "
                     "membrane (default: the study's, else the membrane)")
    one.add_argument("--out", help=RESULTS_HELP + "; where the study's saved calibration is")
    one.add_argument("--figure", help="write the failure / stress-strain figure (PNG)")
    one.add_argument("--json", action="store_true", help=JSON_HELP)
    one.set_defaults(func=test_one_cmd)
    cache = sub.add_parser("cache", help="report a study's task cache (files, size, model "
                           "versions) or clear it")
    cache.add_argument("study", help=STUDY_HELP)
    cache.add_argument("--out", help=RESULTS_HELP)
    cache.add_argument("--json", action="store_true", help=JSON_HELP)
    cache.add_argument("--clear-stale", action="store_true", help="delete the tasks made by "
                       "other code or model versions (they are never reused)")
    cache.add_argument("--clear", action="store_true", help="delete every cached task")
    cache.set_defaults(func=cache_cmd)
    return p


def main(argv=None):
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except InputError as err:
        sys.stderr.write(f"error: {err}\n")
        return 2
