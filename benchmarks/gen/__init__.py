"""Generators of the scaled benchmark families (issue 7), one module per family.

Each module (`rooms`, `clutter`, `packed`, `assignment`) exposes the same small interface, which
`benchmarks/families.py` (writes instances) and `benchmarks/run_all.py` (times them) use:

    NAME: str                      # the family's name, as the harness prints it
    SIZES: tuple[int, ...]         # every size the full run solves, smallest first
    QUICK_SIZES: tuple[int, ...]   # the subset `run_all.py --quick` solves
    SIZE_OFFSET: int               # added to a size before taking its log (clutter: 1,
                                   # so K = 0 counts as size 1)
    def write(size: int, folder: Path) -> Path
        # writes one instance (the problem, and any manifest or robot file it needs)
        # under `folder`, which exists and is empty; returns the problem file's path.
        # Deterministic: the same size and folder give byte-identical files.

Instances are written to a temporary folder, never committed. They name the
repository's `manifests/`, `robots/` and `docs/` by paths relative to the folder they
are written in (each module's `_rel`: they are imported by path, not as a
package), so an instance moved together with the checkout still loads and
no file records where the checkout was.
"""
