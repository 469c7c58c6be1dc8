"""Command line of the codegen package: `python -m mtc_codegen gen --root R --out O [--terrain T ...]`.

Normally run by `mtc gen`, which generates into a temporary folder and then syncs or checks
`generated/`.
"""
import argparse
import importlib
import sys
from pathlib import Path

from .generators import GENERATORS


def terrains_of(root):
    return sorted(p.stem for p in (root / "trajectories").glob("*.json"))


def cmd_gen(args):
    root = Path(args.root).resolve()
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    all_terrains = terrains_of(root)
    terrains = args.terrain or all_terrains
    for t in terrains:
        if t not in all_terrains:
            print("mtc gen: error: terrain %r: no trajectories/%s.json" % (t, t), file=sys.stderr)
            return 2
    for name in GENERATORS:
        mod = importlib.import_module("mtc_codegen." + name)
        if hasattr(mod, "generate_global") and not args.terrain:
            print("gen: %s (global)" % name, file=sys.stderr, flush=True)
            mod.generate_global(root, out)
        if hasattr(mod, "generate_terrain"):
            for t in terrains:
                print("gen: %s %s" % (name, t), file=sys.stderr, flush=True)
                d = out / t
                d.mkdir(parents=True, exist_ok=True)
                mod.generate_terrain(root / "trajectories" / (t + ".json"), d, t)
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m mtc_codegen")
    sub = ap.add_subparsers(dest="cmd", required=True)
    g = sub.add_parser("gen", help="generate into a folder")
    g.add_argument("--root", required=True)
    g.add_argument("--out", required=True)
    g.add_argument("--terrain", action="append")
    args = ap.parse_args(argv)
    if args.cmd == "gen":
        return cmd_gen(args)
    return 2


if __name__ == "__main__":
    sys.exit(main())
