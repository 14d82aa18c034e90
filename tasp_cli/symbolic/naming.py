"""Names in the task's one PDDL namespace: fresh names, the placement encoding's, and
an action's hidden parameters.

Why a module: compile.py names the task's predicates and obstruction.py names the
facts refinement learns later, in the same namespace (PDDL is case-insensitive and
keywords are reserved), so both draw from one :class:`Namer`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from tasp_cli.manifest.common import param_ref
from tasp_cli.symbolic.ir import Param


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


class ActionParams:
    """A skill's parameters as an action's: the declared ones first, then the hidden
    ones compilation adds (``?pose``, ``?slot``, ``?from``, ``?grasp``), each named
    apart from every parameter already there, so that plans print in the user's terms
    by dropping what comes after ``declared``."""

    def __init__(self, declared: dict[str, str]) -> None:
        self.params = [Param(n, t) for n, t in declared.items()]
        self.declared = len(self.params)
        self._taken = set(declared)

    def hidden(self, base: str, type_: str) -> str:
        """Add a hidden parameter of ``type_`` named after ``base``; its reference."""
        name, i = base, 2
        while name in self._taken:
            name, i = f"{base}{i}", i + 1
        self._taken.add(name)
        self.params.append(Param(name, type_))
        return param_ref(name)
