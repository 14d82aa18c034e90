"""The task's initial state: the problem's facts, the robot's start place, derived
facts, and one state predicate per static model (each object's current model true).

Why apart from compile.py: these read the problem's initial world once, before any
skill is translated; compile.py's builder then adds the skills' actions.
"""

from __future__ import annotations

from typing import Any

from tasp_cli.manifest.check import known_types
from tasp_cli.manifest.load import LoadedProblem
from tasp_cli.manifest.model import ModelChange
from tasp_cli.symbolic import abstraction
from tasp_cli.symbolic.ir import Atom
from tasp_cli.symbolic.kinematic import lca as _lca
from tasp_cli.symbolic.kinematic import ref_type as _ref_type
from tasp_cli.symbolic.naming import Namer


def initial_facts(lp: LoadedProblem, specs: dict[str, Any], objects: dict[str, str]
                   ) -> set[Atom]:
    """The problem's init, the robot's start place, and the derived facts (rooms become
    objects, added to ``objects``, only when a derived in_room predicate names them)."""
    m, p = lp.manifest.model, lp.model
    init: set[Atom] = {(lit.predicate, *lit.args) for lit in p.init}
    for skill in m.skills.values():  # the robot's start place, also when init omits it
        if skill.navigate and p.robot.place:
            init.add((skill.navigate.at, p.robot.place))
    for name in p.derive:
        spec = specs.get(name)
        if spec and spec.relation == "in_room" and len(spec.args) == 2:
            objects.update({r: spec.args[1] for r in sorted(p.rooms)})
    init |= abstraction.derive_facts(p, {k: v for k, v in specs.items() if v}, p.derive,
                                     objects, known_types(m))
    return init


def state_predicates(lp: LoadedProblem, types: dict[str, str | None],
                      objects: dict[str, str], predicates: dict[str, tuple[str, ...]],
                      namer: Namer, init: set[Atom]
                      ) -> tuple[dict[str, tuple[str, ...]], dict[str, str]]:
    """Static models -> one state predicate per model name (added to ``predicates``,
    each object's current model to ``init``): (models per object, predicate per model)."""
    m, p = lp.manifest.model, lp.model
    models = {o: tuple(obj.models) for o, obj in sorted(p.objects.items())
              if obj.type and obj.models and o in objects}
    state_types: dict[str, list[str]] = {}
    for o, names in models.items():
        for s in names:
            state_types.setdefault(s, []).append(objects[o])
    for skill in m.skills.values():
        for ch in (skill.envelope.changes if skill.envelope else []):
            if isinstance(ch, ModelChange):
                t = _ref_type(skill, ch.model, objects)
                for s in (ch.from_, ch.to):
                    state_types.setdefault(s, []).append(t)
    state_preds = {s: namer.fresh(f"state_{s}") for s in sorted(state_types)}
    for s, pred in state_preds.items():
        predicates[pred] = (_lca(types, state_types[s]),)
    for o in models:
        init.add((state_preds[str(p.objects[o].state)], o))
    return models, state_preds
