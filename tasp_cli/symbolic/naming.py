"""Names in the task's one PDDL namespace: fresh names, and the placement encoding's.

Why a module: compile.py names the task's predicates and obstruction.py names the
facts refinement learns later, in the same namespace (PDDL is case-insensitive and
keywords are reserved), so both draw from one :class:`Namer`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass


@dataclass(frozen=True)
class PoseSymbols:
    """The placement encoding's names, when placements are symbolic: the pose type and
    its three predicates (an object at a pose, a slot free, a slot on a surface)."""

    type: str
    at_pose: str
    slot_free: str
    slot_on: str


class Namer:
    """Fresh names in the one lowercase PDDL namespace shared by everything."""

    def __init__(self, taken: Iterable[str]) -> None:
        self.taken = {t.lower() for t in taken}

    def fresh(self, base: str) -> str:
        name, i = base, 2
        while name in self.taken:
            name, i = f"{base}_{i}", i + 1
        self.taken.add(name)
        return name
