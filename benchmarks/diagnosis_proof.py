"""The diagnosis loop on hidden-effect data (pipeline.workflow.proof), with its run
counts and wall times: each effect hidden in turn, no hidden effect over
several seeds and on unseen packings, each hidden effect left out.

The measured design is a subset of the study's grid, as a lab would measure
it (default: UCS and Brazilian at 0, 30, 60, 90 deg on two packings). Writes
proof.json, proof.md and one diagnosis report per hidden effect to
<results>/<study>/diagnosis_proof/.

Usage: python benchmarks/diagnosis_proof.py [STUDY] [--resolution quick]
       [--angles 0,30,60,90] [--tests ucs,brazilian] [--confinements 0]
       [--packings 2] [--noise 0.03] [--null-seeds 20] [--effects a,b | --null-only]
       [--specimens K] [--ucs-slenderness 1] [--hidden-value EFFECT=VALUE ...]
       [--name diagnosis_proof] [--out results]

--specimens K measures the hidden effects as a lab would: K replicate
specimens per point on packings the model has never seen (the null cases
always are, with K or the design's packings). --ucs-slenderness adds UCS
tests on specimens of that height / width (the standard is 2) at every angle.
--hidden-value hides an effect's first parameter at VALUE instead of the middle
of its range (a platen friction above about 0.3 locks a standard specimen's ends,
which then bound it below only: docs/modelling.md, Boundaries).
"""
import json
import sys

from proof_args import design_of, floats, parser

from dem_core.effects import get
from pipeline.cli.common import InputError, name_values
from pipeline.workflow.proof import hidden_value, prove
from pipeline.workflow.proof_report import summary_markdown
from pipeline.run.scheduler import open_client


def main():
    ap = parser(__doc__, [0, 30, 60, 90], [0], "ucs,brazilian", 2)
    ap.add_argument("--null-seeds", type=int, default=20)
    ap.add_argument("--effects", help="comma-separated effects to hide (default: all)")
    ap.add_argument("--null-only", action="store_true", help="hide no effect: only the "
                    "null cases")
    ap.add_argument("--specimens", type=int, help="replicate specimens per point on unseen "
                    "packings")
    ap.add_argument("--ucs-slenderness", type=floats, default=[],
                    help="also UCS tests on specimens of these height / width ratios")
    ap.add_argument("--hidden-value", action="append", default=[], metavar="EFFECT=VALUE",
                    help="hide EFFECT's first parameter at VALUE (repeatable)")
    ap.add_argument("--name", default="diagnosis_proof", help="the results subfolder "
                    "(default diagnosis_proof)")
    args = ap.parse_args()
    try:
        hidden = hidden_values(args.hidden_value)
    except (InputError, ValueError) as err:
        ap.exit(2, f"error: {err}\n")
    study, design, base = design_of(args)
    client, cluster = open_client(args.workers)
    try:
        result = prove(design, base, client, client.scheduler.address, noise=args.noise,
                       null_seeds=args.null_seeds, specimens=args.specimens, name=args.name,
                       packing_layout=args.packing_layout, slenderness=args.ucs_slenderness,
                       hidden=hidden,
                       effects=[] if args.null_only else
                       args.effects.split(",") if args.effects else None,
                       log=lambda m: print(m, file=sys.stderr, flush=True))
    finally:
        client.close()
        cluster.close()
    folder = base / args.name
    (folder / "proof.json").write_text(json.dumps(result, indent=1, default=str))
    (folder / "proof.md").write_text(summary_markdown(result, design))
    print(summary_markdown(result, design))


def hidden_values(texts):
    """{effect: value} from EFFECT=VALUE strings; InputError or ValueError naming a
    bad one."""
    out = name_values("--hidden-value", texts, "EFFECT=VALUE, e.g. platen_friction=0.1")
    for name, value in out.items():
        hidden_value(get(name), value)
    return out


if __name__ == "__main__":
    main()
