"""Which part of the pipeline imports which: every import statement in every
module (including those inside functions), grouped by subpackage.

Usage: python benchmarks/import_graph.py [ROOT] [--modules] [--json]

ROOT is a checkout (default: this one). Prints one line per edge, e.g.
``run -> spec``; with --modules, module to module. tests/unit/test_layers.py
checks the same graph against the layering rule.
"""
import argparse
import ast
import json
from pathlib import Path


def module_imports(root):
    """{module: set of pipeline modules it imports} for every module under
    ROOT/pipeline, names like ``pipeline.run.sweep``."""
    root = Path(root)
    out = {}
    for path in sorted((root / "pipeline").rglob("*.py")):
        name = ".".join(path.relative_to(root).with_suffix("").parts)
        name = name[:-len(".__init__")] if name.endswith(".__init__") else name
        found = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                base = node.module
                found.add(base)
                # "from pipeline.run import experiment" imports pipeline.run.experiment
                found.update(f"{base}.{a.name}" for a in node.names)
            elif isinstance(node, ast.Import):
                found.update(a.name for a in node.names)
        modules = {m for m in found if m.startswith("pipeline.") and
                   ((root / m.replace(".", "/")).with_suffix(".py").is_file()
                    or (root / m.replace(".", "/") / "__init__.py").is_file())}
        out[name] = modules - {name}
    return out


def package(module):
    """The subpackage a module belongs to: ``pipeline.run.sweep`` -> ``run``;
    a module directly in pipeline/ (the flat layout) is its own package."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def package_edges(root):
    """Sorted (importer, imported) subpackage pairs."""
    edges = set()
    for mod, imported in module_imports(root).items():
        for other in imported:
            a, b = package(mod), package(other)
            if a != b and b != "pipeline":
                edges.add((a, b))
    return sorted(edges)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("root", nargs="?", default=str(Path(__file__).resolve().parents[1]))
    ap.add_argument("--modules", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    if args.modules:
        edges = sorted((m, o) for m, imp in module_imports(args.root).items() for o in imp)
    else:
        edges = package_edges(args.root)
    if args.json:
        print(json.dumps(edges))
        return
    for a, b in edges:
        print(f"{a} -> {b}")


if __name__ == "__main__":
    main()
