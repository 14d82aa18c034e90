"""Exploration's redraw of an explored head that cannot be planned (simulate/explore.py).

A run whose offset tip target lies inside the object or out of reach used to stop
before the skill and record nothing; the redraw makes it a demonstration, and a run
whose first offset plans must be exactly what it was without the redraw."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tasp_cli.simulate.explore import HEAD_DRAWS, Exploration
from tasp_cli.simulate.targets import Goal

NOMINAL = Goal("arm", None, (np.array([0.8, 0.0, 0.9]), np.array([0.0, 0.0, 0.0, 1.0])),
               0.01, 0.05)


@dataclass
class Planned:
    ok: bool
    x: float


def _explore(seed: int) -> Exploration:
    return Exploration(0.02, np.random.default_rng(seed))


def _draws(seed: int, n: int) -> list[Goal]:
    e = _explore(seed)
    return [e.tip(NOMINAL) for _ in range(n)]


def test_a_first_offset_that_plans_is_the_offset_drawn_without_redraws() -> None:
    tried: list[Goal] = []

    def head(g: Goal) -> Planned:
        tried.append(g)
        return Planned(True, float(g.pose[0][0]))

    goal, plan = _explore(5).reachable(NOMINAL, head)
    first = _draws(5, 1)[0]
    assert len(tried) == 1 and plan.ok
    assert np.array_equal(goal.pose[0], first.pose[0])
    assert np.array_equal(goal.pose[1], first.pose[1])


def test_offsets_the_head_cannot_reach_are_drawn_again_from_the_seeded_stream() -> None:
    draws = _draws(7, HEAD_DRAWS)
    # the head "reaches" only offsets beyond the second draw's x: a real bound on the
    # target, as an arm's reach would be
    bound = sorted(float(d.pose[0][0]) for d in draws)[-2]
    want = next(k for k, d in enumerate(draws) if float(d.pose[0][0]) >= bound)
    assert want >= 1                     # this seed's first offset is out of "reach"

    def head(g: Goal) -> Planned:
        return Planned(float(g.pose[0][0]) >= bound, float(g.pose[0][0]))

    goal, plan = _explore(7).reachable(NOMINAL, head)
    assert plan.ok and np.array_equal(goal.pose[0], draws[want].pose[0])
    again, _ = _explore(7).reachable(NOMINAL, head)       # seeded: the same offset
    assert np.array_equal(again.pose[0], goal.pose[0])


def test_the_redraw_is_bounded_and_keeps_the_last_failure() -> None:
    calls: list[Goal] = []

    def head(g: Goal) -> Planned:
        calls.append(g)
        return Planned(False, float(g.pose[0][0]))

    goal, plan = _explore(3).reachable(NOMINAL, head)
    assert len(calls) == HEAD_DRAWS and not plan.ok
    assert np.array_equal(goal.pose[0], _draws(3, HEAD_DRAWS)[-1].pose[0])
    assert goal.tol_xyz == 0.02 / 4            # an explored goal is held tightly
