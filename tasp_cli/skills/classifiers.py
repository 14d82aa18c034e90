"""Attribute classifiers: predicates decided at execution time from the world's state.

A classifier is ``module:callable`` taking a world view and the predicate's arguments
and returning a bool. The view (``tasp_cli.simulate.executor.WorldView`` in
simulation) offers ``coverage(surface)`` (the fraction of the surface's worked face
that tools have covered, marked from true contacts by the simulator),
``model_of(name)``, ``held()``, ``state`` (run memory), ``predicate`` (the name the
manifest gives the predicate being decided) and ``param(predicate, name, default)``: a
parameter of the skill whose effects decide that predicate, so a threshold lives beside
the skill that must reach it (Erase's ``coverage: 0.9``) and a classifier need not know
what the manifest calls its predicate.
"""

from __future__ import annotations

from typing import Any

#: Default share of the bread's top that must be buttered.
BREAD_COVERAGE = 0.5


def board_dirty(view: Any, board: str) -> bool:
    """dirty(board): less of the board erased than the Erase skill's ``coverage``."""
    return bool(view.coverage(board) < float(view.param(view.predicate, "coverage", 0.9)))


def bread_covered(view: Any, bread: str) -> bool:
    """buttered(bread): enough of the bread's top spread over by the knife blade."""
    need = float(view.param(view.predicate, "coverage", BREAD_COVERAGE))
    return bool(view.coverage(bread) >= need)


def treated(view: Any, mark: str, obj: str) -> bool:
    """Whether a station routine (``tasp_cli.skills.builtin:treat``) gave ``obj`` the
    ``mark``, as the simulator recorded it while the object rested on the station."""
    return obj in view.state.get("treated", {}).get(mark, ())


def treated_clean(view: Any, obj: str) -> bool:
    """cleaned(obj): washed by a sink's routine (``mark: clean``)."""
    return treated(view, "clean", obj)


def treated_cook(view: Any, obj: str) -> bool:
    """cooked(obj): heated by a stove's routine (``mark: cook``)."""
    return treated(view, "cook", obj)
