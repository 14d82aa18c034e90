"""Write instances of the scaled benchmark families (generated, never committed).

Each family is a module in `benchmarks/gen/` (interface in `benchmarks/gen/__init__.py`):
`rooms` (N rooms joined by N-1 doors, each open door blocking something in the next
room), `clutter` (a target behind K movable objects), `packed` (M blocks onto a plate),
`assignment` (N items, each in reach of one of two arms only).

    python benchmarks/families.py rooms --size 3 --out /tmp/rooms3   # one instance
    python benchmarks/families.py packed --out /tmp/packed           # every size
    python benchmarks/families.py --list

Each instance goes to its own folder `OUT/<family>-<size>/`; the problem file's path is
printed, one a line, so `tasp plan` can be run on each. OUT must be empty or absent.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path
from types import ModuleType

GEN = Path(__file__).resolve().parent / "gen"
FAMILIES = ("rooms", "clutter", "packed", "pr2like", "assignment")


def load(name: str) -> ModuleType:
    """Import `benchmarks/gen/<name>.py` by path (benchmarks/ is not a package)."""
    path = GEN / f"{name}.py"
    if not path.is_file():
        raise SystemExit(f"error: family generator {path} not found")
    spec = importlib.util.spec_from_file_location(f"tasp_bench_gen_{name}", path)
    if spec is None or spec.loader is None:
        raise SystemExit(f"error: cannot import {path}")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up
    spec.loader.exec_module(mod)
    for attr in ("NAME", "SIZES", "QUICK_SIZES", "SIZE_OFFSET", "write"):
        if not hasattr(mod, attr):
            raise SystemExit(f"error: {path} lacks {attr} (see benchmarks/gen/__init__.py)")
    return mod


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("family", nargs="?", choices=FAMILIES)
    ap.add_argument("--size", type=int, action="append",
                    help="a size to write (repeatable; default: every size of the family)")
    ap.add_argument("--out", type=Path, help="folder for the instances")
    ap.add_argument("--list", action="store_true", help="list the families and their sizes")
    args = ap.parse_args(argv)
    if args.list:
        for name in FAMILIES:
            mod = load(name)
            print(f"{name}: sizes {list(mod.SIZES)} (quick {list(mod.QUICK_SIZES)}, "
                  f"offset {mod.SIZE_OFFSET})")
        return 0
    if args.family is None or args.out is None:
        ap.error("a family and --out are required (or --list)")
    mod = load(args.family)
    sizes = args.size or list(mod.SIZES)
    bad = [s for s in sizes if s < min(mod.SIZES)]
    if bad:
        ap.error(f"{args.family} sizes start at {min(mod.SIZES)}, not {bad}")
    if args.out.exists() and (not args.out.is_dir() or any(args.out.iterdir())):
        ap.error(f"{args.out} exists and is not an empty folder")
    for size in sizes:
        folder = args.out / f"{args.family}-{size}"
        folder.mkdir(parents=True)
        try:
            print(mod.write(size, folder))
        except ValueError as e:       # a size the generator's geometry cannot hold
            ap.error(f"{args.family} size {size}: {e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
