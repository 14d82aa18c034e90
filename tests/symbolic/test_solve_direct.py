"""Fast Downward's translator and search binary, run directly (not through its driver):
the CPU budget of the optimal search ends it with Outcome.BUDGET, the wall-clock
deadline kills it with Outcome.TIMEOUT, and lama-first still solves the same task."""

from __future__ import annotations

import random

import pytest

from tasp_cli.symbolic import solve

pytestmark = pytest.mark.slow      # about a CPU second of search, on purpose

DOMAIN = """(define (domain bw) (:requirements :strips)
(:predicates (on ?x ?y) (ontable ?x) (clear ?x) (handempty) (holding ?x))
(:action pick-up :parameters (?x) :precondition (and (clear ?x) (ontable ?x) (handempty))
 :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x)))
(:action put-down :parameters (?x) :precondition (holding ?x)
 :effect (and (not (holding ?x)) (clear ?x) (handempty) (ontable ?x)))
(:action stack :parameters (?x ?y) :precondition (and (holding ?x) (clear ?y))
 :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (handempty) (on ?x ?y)))
(:action unstack :parameters (?x ?y) :precondition (and (on ?x ?y) (clear ?x) (handempty))
 :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (handempty)) (not (on ?x ?y)))))"""


def blocks(n: int, seed: int) -> str:
    """One tower of n blocks to be rebuilt in another order: optimal search with LM-cut
    takes far more than a CPU second at n = 16, lama-first well under one."""
    rnd = random.Random(seed)
    names = [f"b{i}" for i in range(n)]

    def tower(order: list[str]) -> str:
        facts = [f"(ontable {order[0]})", f"(clear {order[-1]})"]
        facts += [f"(on {order[i + 1]} {order[i]})" for i in range(n - 1)]
        return " ".join(facts)

    start, goal = names[:], names[:]
    rnd.shuffle(start)
    rnd.shuffle(goal)
    return (f"(define (problem p) (:domain bw) (:objects {' '.join(names)}) "
            f"(:init (handempty) {tower(start)}) (:goal (and {tower(goal)})))")


def test_budget_timeout_and_satisficing() -> None:
    problem = blocks(16, 3)
    run = solve.run_driver(DOMAIN, problem, solve.OPTIMAL, deadline=solve.Deadline(None),
                           budget=1.0)
    assert run.outcome is solve.Outcome.BUDGET
    run = solve.run_driver(DOMAIN, problem, solve.OPTIMAL, deadline=solve.Deadline(0.3))
    assert run.outcome is solve.Outcome.TIMEOUT
    run = solve.run_driver(DOMAIN, problem, solve.SATISFICING, deadline=solve.Deadline(None))
    assert run.outcome is solve.Outcome.SOLVED and not run.optimal and run.plan
