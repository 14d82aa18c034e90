"""Refining one task plan step by step: the step cache, back-jumps, re-refinement.

Why a step's cache key holds its start state: a step's refinement is only valid in the
world it was refined from. After a back-jump re-samples step j, every later step starts
from another world and must be refined again (a *re-refinement*, counted in the
stats); a key of (plan prefix, attempt) alone would hand back refinements made in the
world before j changed, and the failing step would see the same world again.

Why the random stream is keyed by (round, plan prefix, attempt) and not by the start
state: a step refined again from another world may draw the same samples (they are
tried in a new world); what must change is the world, and it does.

Back-jumps (conflict-directed): a step that fails after its sample rounds jumps back
to the latest earlier step that changed an object in its way or moved a joint group
it collided with; failing that, to the latest step whose continuous choice it read
(refine/deps.py). A jump target re-samples avoiding the samples it already took, and
when its own budget is spent the remaining candidates (what the failing step read)
are passed on to it, so the search goes further back instead of stopping.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

from tasp_cli.refine import deps
from tasp_cli.refine.result import Choice, ChoiceKind, Sampled, StepFailure, StepRefinement

if TYPE_CHECKING:
    from tasp_cli.refine.atam import Refiner


@dataclass(frozen=True)
class BackJump:
    """One back-jump: from the failing step to the step re-sampled, and why."""

    from_step: int
    to_step: int
    reason: str               # the failure of from_step
    because: str              # "it placed c1, in the way" / "it read the grasp of j0 ..."

    def to_json(self) -> dict[str, Any]:
        return {"from": self.from_step + 1, "to": self.to_step + 1, "reason": self.reason,
                "because": self.because}


@dataclass
class Trace:
    """What refining one task plan did (the last call of ``Refiner.refine_plan``)."""

    backjumps: list[BackJump] = field(default_factory=list)
    #: step indices refined again from another start state, in order
    re_refined: list[int] = field(default_factory=list)
    #: the world before each step, for the prefix that was last refined
    starts: list[Any] = field(default_factory=list)
    plan: tuple[str, ...] = ()


def search(ref: Refiner, plan: Sequence[Any], round_: int
           ) -> tuple[list[StepRefinement] | None, int, StepFailure | None]:
    """(refinements, n, None) or (None, failing step, failure with reads/exhausted)."""
    return _Search(ref, plan, round_).run()


class _Search:
    """The state of refining one task plan: per step its start world, refinement,
    attempt, samples to avoid; the steps a back-jump target inherited."""

    def __init__(self, ref: Refiner, plan: Sequence[Any], round_: int) -> None:
        self.ref, self.plan, self.round_ = ref, plan, round_
        self.w = ref.world
        n = self.n = len(plan)
        self.named = deps.named_configurations(self.w, ref.lp)
        self.snaps: list[Any] = [self.w.snapshot()] + [None] * n
        self.refs: list[StepRefinement | None] = [None] * n
        self.attempt = [0] * n
        self.tried: list[set[Sampled]] = [set() for _ in range(n)]
        self.inherited: dict[int, set[int]] = {}
        self.done_from: dict[int, Any] = {}
        self.trace = ref.trace = Trace(plan=tuple(str(s) for s in plan))
        self.rounds = max(1, ref.settings.samples_per_step // 3)
        self.total = 0
        self.last_fail: tuple[int, StepFailure] = (0, StepFailure("not started"))

    def run(self) -> tuple[list[StepRefinement] | None, int, StepFailure | None]:
        ref, n = self.ref, self.n
        i, exhausted = 0, False
        while i < n:
            ref.clock.check()
            if self.total >= ref.settings.max_step_attempts:
                break
            res = self._step(i)
            if isinstance(res, StepRefinement):
                i += 1
                continue
            res = self._failed(i, res)
            self.attempt[i] += 1
            if self.attempt[i] < self.rounds and not res.diagnosis.get("definite") \
                    and not res.other_arm:
                continue          # another sample round (a definite failure needs none,
                # nor one where another arm, placed by an earlier step, is in every way)
            jump = _target(ref, self.plan, self.refs, i, res, self.attempt, self.rounds,
                           self.inherited)
            if jump is None:
                exhausted = True
                break
            i = self._jump(i, res, *jump)
        self.trace.starts = list(self.snaps)
        if i == n and n and ref.lp.model.goal_configuration:
            final = ref._goal_configuration(self.round_)
            if isinstance(final, StepFailure):
                self.last_fail, i = (n - 1, final), n - 1
            else:
                last = self.refs[n - 1]
                assert last is not None
                self.refs[n - 1] = replace(last, segments=[*last.segments, *final])
        self.w.restore(self.snaps[0])
        if i == n:
            return [r for r in self.refs if r is not None], n, None
        k, failure = self.last_fail
        return None, k, replace(failure, exhausted=exhausted)

    def _step(self, i: int) -> StepRefinement | StepFailure:
        """Refine step i from the world it starts from, or take it from the cache."""
        ref, w, plan = self.ref, self.w, self.plan
        prefix = tuple(str(s) for s in plan[: i + 1])
        seed_key = (self.round_, prefix, self.attempt[i])
        nxt = str(plan[i + 1]) if i + 1 < self.n else None
        # the step's hidden symbols (a grasp family) change what it may sample
        key = (*seed_key, nxt, self.snaps[i], frozenset(self.tried[i]),
               tuple(getattr(plan[i], "symbols", ())))
        w.restore(self.snaps[i])
        cached = ref.cache.get(key)
        if cached is not None:
            res: StepRefinement | StepFailure = cached[0]
            end = cached[1]
            w.restore(end)
        else:
            t_step = time.perf_counter()
            res = ref.refine_step(plan, i, seed_key, frozenset(self.tried[i]))
            ref.step_time[prefix] = ref.step_time.get(prefix, 0.0) + \
                time.perf_counter() - t_step
            ref.step_tries[prefix] = ref.step_tries.get(prefix, 0) + 1
            self.total += 1
            end = w.snapshot()
            if isinstance(res, StepRefinement):
                ref.cache[key] = (res, end)
                if i in self.done_from and self.done_from[i] != self.snaps[i]:
                    self.trace.re_refined.append(i)
                    ref.re_refined.append({"step": i + 1, "round": self.round_})
        if isinstance(res, StepRefinement):
            self.done_from[i] = self.snaps[i]
            self.refs[i] = res
            self.snaps[i + 1] = end
            ref.steps_refined += 1
            ref.progress(f"refined step {i + 1}/{self.n}: {plan[i]}")
        return res

    def _failed(self, i: int, res: StepFailure) -> StepFailure:
        """The failure with what the step read; kept if it is the deepest so far."""
        w = self.w
        reads = deps.read_by(w, self.plan[i].args, res,
                             deps.setters(w, self.refs, i, self.named))
        if res.diagnosis.get("definite"):
            # out of reach from every base pose the step may use, whatever the arm does
            # and however the tool is held: only moving what the target is on helps
            reads = tuple(c for c in reads if c.kind is ChoiceKind.POSE
                          and c.subject == res.diagnosis.get("relative_to"))
        res = replace(res, reads=reads)
        if i >= self.last_fail[0] or self.last_fail[1].reason == "not started":
            self.last_fail = (i, res)     # the deepest failure is the one that explains
        return res

    def _jump(self, i: int, res: StepFailure, j: int, because: str) -> int:
        """Back-jump from step i to step j: j re-samples avoiding what it took, the
        steps after it start afresh, j inherits the rest of what i read."""
        rest = {c.step for c in res.reads} | self.inherited.pop(i, set())
        self.inherited[j] = self.inherited.get(j, set()) | {k for k in rest if k < j}
        self.ref.progress(f"back-jump: step {i + 1} failed ({res.reason}); back to step "
                          f"{j + 1}, {because}")
        self.trace.backjumps.append(BackJump(i, j, res.reason, because))
        self.ref.jump_log.append({**self.trace.backjumps[-1].to_json(), "round": self.round_})
        ref_j = self.refs[j]
        if ref_j is not None and ref_j.choice is not None:
            self.tried[j].add(ref_j.choice)
        for k in range(j + 1, i + 1):
            self.attempt[k] = 0
            self.tried[k] = set()
            self.refs[k] = None
        self.attempt[j] += 1
        return j


def _target(ref: Refiner, plan: Sequence[Any], refs: Sequence[StepRefinement | None],
            i: int, failure: StepFailure, attempt: Sequence[int], rounds: int,
            inherited: dict[int, set[int]]) -> tuple[int, str] | None:
    """Where to jump from failing step i, and why; None when no earlier step can help
    (or every one that could has spent its back-jump budget)."""
    # a jump target gets as many samples as a step has (each one avoiding those taken)
    jumps = max(2 * rounds, ref.settings.samples_per_step)

    def open_(j: int) -> bool:
        return refs[j] is not None and attempt[j] + 1 < jumps

    j = ref._backjump(plan, refs, i, failure)
    if j is not None and open_(j):
        return j, "which changed what is in the way"
    w = ref.world
    changeable = set(w.movable_or_articulated()) - set(w.attached())
    if changeable.intersection(failure.colliders):
        # something changeable no earlier step put there is in the way: that is for
        # blame to find (an obstruction fact), not for re-sampling earlier choices
        return None
    by_step: dict[int, Choice] = {}
    for c in failure.reads:
        by_step.setdefault(c.step, c)
    for k in sorted(set(by_step) | inherited.get(i, set()), reverse=True):
        if k < i and open_(k):
            why = by_step.get(k)
            return k, (f"whose choice it read: {why.describe()}" if why is not None else
                       "whose choice a later failing step read")
    return None
