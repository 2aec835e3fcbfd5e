"""The diagnosis loop on hidden-effect data (pipeline.workflow.proof), with its run
counts and wall times: each effect hidden in turn, no hidden effect over
several seeds and on unseen packings, each hidden effect left out.

The measured design is a subset of the study's grid, as a lab would measure
it (default: UCS and Brazilian at 0, 30, 60, 90 deg on two packings). Writes
proof.json, proof.md and one diagnosis report per hidden effect to
<results>/<study>/diagnosis_proof/.

Usage: python benchmarks/diagnosis_proof.py [STUDY] [--resolution quick]
       [--angles 0,30,60,90] [--tests ucs,brazilian] [--confinements 0]
       [--packings 2] [--noise 0.03] [--null-seeds 5] [--effects a,b] [--out results]
"""
import argparse
import json
import sys

from pipeline.workflow.proof import prove
from pipeline.workflow.proof_report import summary_markdown
from pipeline.workflow.study import output_dir
from pipeline.run.scheduler import open_client
from pipeline.spec.study import load_study


def _floats(text):
    return [float(v) for v in text.split(",")]


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("study", nargs="?", default="studies/quartz_schist.py")
    ap.add_argument("--resolution", default="quick")
    ap.add_argument("--angles", type=_floats, default=[0, 30, 60, 90])
    ap.add_argument("--confinements", type=_floats, default=[0])
    ap.add_argument("--tests", default="ucs,brazilian")
    ap.add_argument("--packings", type=int, default=2)
    ap.add_argument("--noise", type=float, default=0.03)
    ap.add_argument("--null-seeds", type=int, default=5)
    ap.add_argument("--effects", help="comma-separated effects to hide (default: all)")
    ap.add_argument("--out", help="results folder (default results/)")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    study = load_study(args.study, args.resolution)
    design = study.subset(args.angles, args.confinements, args.tests.split(","),
                          args.packings)
    base = output_dir(study, args.out)
    client, cluster = open_client(args.workers)
    try:
        result = prove(design, base, client, client.scheduler.address, noise=args.noise,
                       null_seeds=args.null_seeds,
                       effects=args.effects.split(",") if args.effects else None,
                       log=lambda m: print(m, file=sys.stderr, flush=True))
    finally:
        client.close()
        cluster.close()
    folder = base / "diagnosis_proof"
    (folder / "proof.json").write_text(json.dumps(result, indent=1, default=str))
    (folder / "proof.md").write_text(summary_markdown(result, design))
    print(summary_markdown(result, design))


if __name__ == "__main__":
    main()
