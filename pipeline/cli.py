"""`python -m pipeline <command>` / `dem-study <command>`."""
import argparse
import logging
import sys

log = logging.getLogger("pipeline")


def _run(args):
    # The study runner lands with the pipeline issue; until then say so plainly.
    sys.stdout.write(f"study runner not available yet: would run {args.study} at "
                     f"'{args.resolution}' resolution\n")
    return 0


def build_parser():
    p = argparse.ArgumentParser(prog="dem-study", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a parameter study")
    run.add_argument("study")
    run.add_argument("--resolution", default="quick", choices=("tiny", "quick", "paper"))
    run.set_defaults(func=_run)
    return p


def main(argv=None):
    args = build_parser().parse_args(argv)
    return args.func(args)
