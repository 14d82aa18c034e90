"""The `pr2like` family (issue 17): PDDLStream's packed problem with M blocks.

The generator is `packed.py`'s (`render_pr2like`: the peer's legged table and 1 mm plate,
blocks laid out at random from a seed, a free base); this module gives it the family
interface of `benchmarks/gen/__init__.py`. Every size uses layout seed 0, so an
instance is one fixed file per size; any M >= 1 is accepted (the layout is refused
only when the table has no room left for a block 5 cm from the others).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

NAME = "pr2like"
SIZES: tuple[int, ...] = tuple(range(1, 10))   # 9 fill the plate; any M >= 1 with --sizes
QUICK_SIZES: tuple[int, ...] = (1,)
SIZE_OFFSET = 0
LAYOUT_SEED = 0


def _packed():  # type: ignore[no-untyped-def]
    """packed.py, imported by path as families.py imports every generator."""
    name = "tasp_bench_gen_packed"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, Path(__file__).parent / "packed.py")
        assert spec is not None and spec.loader is not None
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
    return sys.modules[name]


def write(size: int, folder: Path) -> Path:
    """Write the instance of ``size`` blocks (layout seed 0) under ``folder``."""
    return _packed().write_pr2like(size, Path(folder), LAYOUT_SEED)
