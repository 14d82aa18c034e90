"""Refinement settings: one frozen object passed down, never a global.

Every search is bounded by counts (task plans, samples per step, backtracks, motion
planner iterations) so the same inputs and seed give the same plan; the wall-clock
``time_limit`` is only a failsafe, and hitting it is reported (exit 5).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class RefineSettings:
    seed: int = 0
    #: task plans tried before giving up (exit 4); a plan that teaches a new obstruction
    #: fact does not count (it narrowed the task level by a shown fact), up to
    #: ``max_facts`` of them, so the budget does not cap the size of a solvable problem
    max_task_plans: int = 12
    #: obstruction facts whose plans are not counted against ``max_task_plans``
    max_facts: int = 256
    #: samples of continuous choices (base pose, grasp, IK solution, placement) per step
    samples_per_step: int = 6
    #: IK restarts per sampled target
    ik_restarts: int = 30
    #: total step refinements (successful or not) across backtracking, per task plan
    max_step_attempts: int = 120
    #: motion-planner iteration budget per query
    motion_iterations: int = 4000
    #: count budget for --anytime: extra task plans / refinements looking for a cheaper plan
    anytime_plans: int = 0
    #: learn obstruction facts from geometric failures (False: the --no-learning ablation)
    learning: bool = True
    #: where to replan after a failure that taught something: "graph" (the deepest
    #: refined node the new facts leave valid, when its plan is no longer) or "root"
    replan: str = "graph"
    #: the wall-clock failsafe in seconds (None: none)
    time_limit: float | None = None
    #: the task planner of every task-level search (``tasp plan --planner``)
    planner: str = "auto"
    #: the ``time.perf_counter()`` the limit counts from (None: when refinement starts);
    #: the CLI passes its process's start, so the limit covers start-up too. Not stored
    #: in the bundle (it is no setting of the plan)
    clock_start: float | None = None
