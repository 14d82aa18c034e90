"""The task as PDDL text, and as a unified-planning Problem.

Why two routes. Any unified-planning model object needs an ``Environment``, and creating
one imports ``unified_planning.engines`` and with it ConfigSpace and scipy: 1.2-1.4 s
measured here, on every CLI call, even when only ``unified_planning.model`` and ``io`` are
imported. Printing PDDL from our own model takes a millisecond. So ``tasp compile`` and the
default Fast Downward route print PDDL here (``domain_text``/``problem_text``), and
``to_up`` builds the unified-planning Problem for the API, for ``--planner`` engines that run
through unified-planning, and for its PlanValidator. Tests check that both routes give the
same plans and that unified-planning's PDDLReader reads what we print.

Everything is emitted in a fixed order (objects and initial atoms sorted), so the PDDL is
byte-identical from run to run and under any ``PYTHONHASHSEED``.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from tasp_cli.manifest.common import is_param, param_name, param_ref
from tasp_cli.manifest.literals import Lit
from tasp_cli.symbolic.ir import ROOT, Action, Task


def environment() -> Any:
    """unified-planning's global environment with its credits banner silenced (it would
    otherwise be printed on stdout, where only data belongs)."""
    from unified_planning.environment import get_environment

    env = get_environment()
    env.credits_stream = None
    return env


@dataclass
class UPTask:
    """A unified-planning problem built from a ``Task`` (for its engines and validator)."""

    problem: Any
    task: Task

    def texts(self) -> tuple[str, str]:
        """(domain, problem) PDDL as unified-planning's own writer prints them."""
        from unified_planning.io import PDDLWriter

        writer = PDDLWriter(self.problem)
        return writer.get_domain(), writer.get_problem()


def to_up(task: Task) -> UPTask:
    from unified_planning.model import Fluent, InstantaneousAction, Object, Problem
    from unified_planning.model.metrics import MinimizeSequentialPlanLength

    env = environment()
    tm, em = env.type_manager, env.expression_manager
    used = {t for sig in task.predicates.values() for t in sig}
    used |= {p.type for a in task.actions for p in a.params}
    root = tm.UserType(ROOT) if ROOT in used else None
    up_types: dict[str, Any] = {ROOT: root} if root is not None else {}

    def utype(name: str) -> Any:
        if name not in up_types:
            parent = task.types.get(name)
            up_types[name] = tm.UserType(name, utype(parent) if parent else root)
        return up_types[name]

    problem = Problem(task.name, environment=env)
    fluents = {}
    for name, sig in task.predicates.items():
        params = OrderedDict((f"x{i}", utype(t)) for i, t in enumerate(sig, start=1))
        fluents[name] = Fluent(name, tm.BoolType(), _signature=params, environment=env)
        problem.add_fluent(fluents[name], default_initial_value=False)
    objects = {n: Object(n, utype(t), env) for n, t in sorted(task.objects.items())}
    problem.add_objects(list(objects.values()))

    def expr(lit: Lit, params: dict[str, Any]) -> Any:
        args = [params[a] if is_param(a) else objects[a] for a in lit.args]
        atom = fluents[lit.predicate](*args)
        return em.Not(atom) if lit.negated else atom

    for action in task.actions:
        ua = InstantaneousAction(action.name, _parameters=OrderedDict(
            (p.name, utype(p.type)) for p in action.params), _env=env)
        params = {param_ref(p.name): ua.parameter(p.name) for p in action.params}
        for lit in action.pre:
            ua.add_precondition(expr(lit, params))
        for lit in action.eff:
            ua.add_effect(expr(lit.positive, params), not lit.negated)
        problem.add_action(ua)
    for atom in sorted(task.init):
        problem.set_initial_value(fluents[atom[0]](*(objects[a] for a in atom[1:])), True)
    for lit in task.goal:
        problem.add_goal(expr(lit, {}))
    problem.add_quality_metric(MinimizeSequentialPlanLength(environment=env))
    return UPTask(problem, task)


# ------------------------------------------------------------------ PDDL text


def _lit(lit: Lit) -> str:
    args = [f"?{param_name(a)}" if is_param(a) else a for a in lit.args]
    atom = f"({' '.join([lit.predicate, *args])})"
    return f"(not {atom})" if lit.negated else atom


def _typed(names: Sequence[str], types: Sequence[str]) -> str:
    return " ".join(f"{n} - {t}" for n, t in zip(names, types, strict=True))


def constants(task: Task) -> list[str]:
    """Objects named inside action schemas: PDDL wants them declared in the domain."""
    used = {a for act in task.actions for lit in (*act.pre, *act.eff) for a in lit.args
            if not is_param(a)}
    return sorted(used)


def _action(action: Action) -> str:
    params = " ".join(f"?{p.name} - {p.type}" for p in action.params)
    pre = " ".join(_lit(x) for x in action.pre)
    eff = " ".join([*(_lit(x) for x in action.eff), "(increase (total-cost) 1)"])
    return (f" (:action {action.name}\n  :parameters ({params})\n"
            f"  :precondition (and {pre})\n  :effect (and {eff}))\n")


def domain_text(task: Task) -> str:
    """The domain; every action costs 1, so the metric is the plan length."""
    out = [f"(define (domain {task.name}-domain)\n",
           " (:requirements :strips :typing :negative-preconditions :action-costs)\n",
           " (:types\n"]
    children: dict[str, list[str]] = {}
    for t, parent in task.types.items():
        children.setdefault(parent or ROOT, []).append(t)
    for parent in [ROOT, *task.types]:
        if children.get(parent):
            out.append(f"    {' '.join(children[parent])} - {parent}\n")
    out.append(" )\n")
    consts = constants(task)
    if consts:
        out.append(f" (:constants {_typed(consts, [task.objects[c] for c in consts])})\n")
    out.append(" (:predicates\n")
    for name, sig in task.predicates.items():
        args = _typed([f"?x{i}" for i in range(1, len(sig) + 1)], sig)
        out.append(f"    ({name}{' ' + args if args else ''})\n")
    out.append(" )\n (:functions (total-cost) - number)\n")
    out.extend(_action(a) for a in task.actions)
    out.append(")\n")
    return "".join(out)


def problem_text(task: Task) -> str:
    consts = set(constants(task))
    objs = [o for o in sorted(task.objects) if o not in consts]
    init = "".join(f"    ({' '.join(atom)})\n" for atom in sorted(task.init))
    goal = " ".join(_lit(g) for g in task.goal)
    return (f"(define (problem {task.name})\n (:domain {task.name}-domain)\n"
            f" (:objects {_typed(objs, [task.objects[o] for o in objs])})\n"
            f" (:init\n{init}    (= (total-cost) 0)\n )\n"
            f" (:goal (and {goal}))\n (:metric minimize (total-cost))\n)\n")


def parse_plan(text: str) -> list[tuple[str, tuple[str, ...]]]:
    """A PDDL plan file (Fast Downward's ``sas_plan``) -> (action, arguments)."""
    steps = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith(";"):
            continue
        words = line.strip("()").lower().split()
        steps.append((words[0], tuple(words[1:])))
    return steps


def plan_text(steps: Sequence[tuple[str, Sequence[str]]]) -> str:
    """A plan in the PDDL plan-file format (what ``plan.pddl`` in a bundle holds)."""
    return "".join(f"({' '.join([name, *args])})\n" for name, args in steps)
