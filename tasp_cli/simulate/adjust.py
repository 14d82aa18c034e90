"""Execution-time adjustment: re-resolve a step's envelope targets against observed
poses and re-plan its head and tail motions, never the task.

The CIP structure is what makes this possible (docs/execution.md): a step's head
ends anywhere inside the initiation envelope and its tail starts wherever the skill
ended, so both are ordinary motion queries that can be asked again. The rule, per
motion:

- keep the planned motion if it still does its job: the planned initiation is still
  inside the re-resolved envelope (the same tolerance the planner used), the robot is
  where the motion starts, and the motion is collision-free in the belief world;
- otherwise solve IK near the planned configuration and re-plan with the same motion
  planner the refinement used (``tasp_cli.motion``), straight approaches and retreats
  included. A navigation step re-plans when the robot is not at its start or its goal
  moved with the object the next step's base region is relative to.
"""

from __future__ import annotations

import contextlib
from collections.abc import Sequence
from typing import Any

import numpy as np

from tasp_cli.bundle.format import Step
from tasp_cli.manifest.model import Skill
from tasp_cli.motion import envelope as env
from tasp_cli.motion.bind import bind, navigate_base
from tasp_cli.motion.planner import PlannerSettings, plan_motion
from tasp_cli.motion.seeding import derive_seed
from tasp_cli.simulate.targets import Goal, Path, Plan
from tasp_cli.world.kinematics import ik, tool_pose
from tasp_cli.world.pathcheck import check_path
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import PoseT, angle_between, slerp

#: Configurations closer than this (max-norm) are "the same" (rad or m).
SAME_Q = 1e-4
#: IK attempts seeded near the planned configuration before random restarts.
NEAR_TRIES = 6
#: An object this far (m, rad) from where the plan has it has moved.
MOVED = 1e-3


def touching(world: World, named: Sequence[str], group: str | None) -> list[tuple[str, str]]:
    """Contacts a step may make (as refinement allows them): its hand on the objects it
    names, and what it holds on them."""
    objs = [n for n in named if n in world.object_names()]
    pairs = [(o, link) for o in objs for link in (world.hand_links(group) if group else [])]
    for held in world.attached():
        pairs += [(held, o) for o in objs if o != held]
    return pairs


class Adjuster:
    """Re-plans heads, tails and navigation in the belief world, seeded per step."""

    def __init__(self, belief: World, seed: int, planner: PlannerSettings | None = None,
                 plan_world: World | None = None):
        self.w = belief
        self.plan_world = plan_world
        self.seed = seed
        self.planner = planner or PlannerSettings()

    def _rng(self, *key: object) -> np.random.Generator:
        return np.random.default_rng(derive_seed(self.seed, "simulate", *key))

    def tool_at(self, goal: Goal, q: np.ndarray) -> PoseT:
        joints = self.w.group_joints(goal.group)
        before = self.w.get_positions(joints)
        self.w.set_positions(joints, q)
        try:
            return tool_pose(self.w, goal.group, goal.tool)
        finally:
            self.w.set_positions(joints, before)

    def free(self, paths: Sequence[Path], named: frozenset[str]) -> bool:
        """Can the planned paths be kept? Yes if they are free in the belief world, and
        also if what they hit is where the plan said it is, held as the plan held it:
        then the plan itself is at fault (a tampered trajectory), and executing it fails
        with the reason instead of being quietly re-planned. Only a world that moved
        justifies re-planning, and a held object sitting otherwise in the hand than
        planned (a physical grasp is never exactly the planned one) is such a move."""
        snap = self.w.snapshot()
        try:
            for path in paths:
                hit = check_path(self.w, path.joints, path.points, named)
                if hit is None:
                    continue
                if any(n in self.moved() for n in hit[1]):
                    return False
                if self._regrasped() and not self._hits_as_planned(path, named):
                    return False
            return True
        finally:
            self.w.restore(snap)

    def _movables_in_contact(self) -> frozenset[str]:
        """Movable objects the robot or what it holds touches in the belief now."""
        held = set(self.w.attached())
        movable = set(self.w.movable_or_articulated())
        names = {n for c in self.w.checker.contacts() for n in (c.body_a, c.body_b)}
        return frozenset(n for n in names if n in movable and n not in held)

    def _regrasped(self) -> dict[str, tuple[str, PoseT]]:
        """Held objects the belief holds otherwise than the plan: name -> (group, the
        plan's grasp)."""
        if self.plan_world is None:
            return {}
        planned = self.plan_world.attached()
        out: dict[str, tuple[str, PoseT]] = {}
        for name, group in self.w.attached().items():
            if planned.get(name) != group:
                continue
            a, b = self.w.grasp_of(name), self.plan_world.grasp_of(name)
            if float(np.linalg.norm(a[0] - b[0])) > MOVED or angle_between(a[1], b[1]) > MOVED:
                out[name] = (group, b)
        return out

    def _hits_as_planned(self, path: Path, named: frozenset[str]) -> bool:
        """Does the path collide with every held object in its planned grasp?"""
        snap = self.w.snapshot()
        try:
            for name, (group, grasp) in self._regrasped().items():
                self.w.detach(name)
                self.w.attach(name, group, grasp)
            return check_path(self.w, path.joints, path.points, named) is not None
        finally:
            self.w.restore(snap)

    def moved(self) -> set[str]:
        """Objects the belief has elsewhere (or in another state) than the plan."""
        if self.plan_world is None:
            return set(self.w.object_names())
        out = set()
        for name in self.w.object_names():
            a, b = self.w.object_pose(name), self.plan_world.object_pose(name)
            if (float(np.linalg.norm(a[0] - b[0])) > MOVED or angle_between(a[1], b[1]) > MOVED
                    or self.w.model_of(name) != self.plan_world.model_of(name)):
                out.add(name)
        return out

    def _ik(self, goal: Goal, pose: PoseT, seed_q: Any, key: tuple[Any, ...],
            named: frozenset[str], allow: bool) -> np.ndarray | None:
        """IK near the planned configuration first (small nudges of it: the planner
        checked the skill's nominal motion from that branch), then anywhere."""
        pairs = touching(self.w, sorted(named), goal.group) if allow else []
        ctx = self.w.checker.allowed(pairs) if pairs else contextlib.nullcontext()
        rng = self._rng(*key, "ik")
        seed = np.asarray(seed_q, dtype=float)
        with ctx:
            for attempt in range(NEAR_TRIES + 1):
                near = attempt < NEAR_TRIES
                start = seed if attempt == 0 else (seed + rng.normal(0.0, 0.15, len(seed))
                                                   if near else seed)
                r = ik(self.w, goal.group, pose[0], pose[1], goal.tol_xyz, goal.tol_rpy, rng,
                       tool=goal.tool, seed=start, max_restarts=1 if near else 10,
                       ignore=named if allow else frozenset())
                if r.ok and r.q is not None:
                    return np.asarray(r.q)
        return None

    # ------------------------------------------------------------------ head
    def head(self, step: Step, skill: Skill, goal: Goal, named: frozenset[str]) -> Plan:
        joints = self.w.group_joints(goal.group)
        planned = [Path.of(s) for s in step.segments if s.kind == "head"]
        q_now = self.w.get_positions(joints)
        q_init = np.array([step.initiation[j] for j in joints])
        approach = approach_offset(skill)
        if approach is not None and goal.approach_in is not None:
            approach = tuple(float(v) for v in goal.approach_in @ np.asarray(approach))
        still_in = goal.holds(self.tool_at(goal, q_init))
        at_start = bool(planned) and planned[0].joints == joints and \
            float(np.max(np.abs(planned[0].points[0] - q_now))) < SAME_Q
        if still_in and at_start and self.free(planned, named):
            return Plan(planned)
        key = (step.index, "head")
        q_goal = q_init if still_in else self._ik(goal, goal.pose, q_init, key, named, True)
        if q_goal is None:
            return Plan([], True, "no IK solution reaches the re-resolved initiation target")
        q_pre: np.ndarray | None = q_goal
        pre_pose = goal.pose
        seg: Path | None = None
        if approach is not None:
            pre_pose = env.offset_pose(goal.pose, approach)
            q_pre, seg = self._approach(goal, q_goal, pre_pose, planned, named, key)
            if seg is None:
                return Plan([], True, "no IK solution at the re-resolved pre-pose"
                            if q_pre is None else "the straight approach to the "
                            "re-resolved target is blocked or out of reach")
        assert q_pre is not None
        pairs = touching(self.w, sorted(named), goal.group) if approach is None else []
        free = self._plan(joints, q_now, q_pre, (*key, "free"), pairs)
        if not free.ok:
            return free
        return Plan([*free.paths, *([seg] if seg is not None else [])], True)

    def _approach(self, goal: Goal, q_goal: np.ndarray, pre_pose: PoseT, planned: list[Path],
                  named: frozenset[str], key: tuple[Any, ...]
                  ) -> tuple[np.ndarray | None, Path | None]:
        """The straight approach from the pre-pose to the target: (the configuration it
        starts from, the path), the path None when there is none. From an IK solution at
        the pre-pose first (the planned one if it still holds); when that has none, or
        its straight line is blocked or leaves the reach, the line is traced backwards
        from the configuration at the target and reversed: after the support turned, the
        pre-pose IK near the planned branch can fail where the target's own branch
        still backs straight out."""
        seed_q = planned[0].points[-1] if len(planned) > 1 else q_goal
        pre_goal = Goal(goal.group, goal.tool, pre_pose, goal.tol_xyz, goal.tol_rpy)
        q_pre: np.ndarray | None = np.asarray(seed_q)
        if not (len(planned) > 1 and pre_goal.holds(self.tool_at(goal, seed_q))):
            q_pre = self._ik(pre_goal, pre_pose, seed_q, (*key, "pre"), named, False)
        if q_pre is not None:
            seg = self.cartesian(goal.group, q_pre, pre_pose, goal.pose, goal.tool, "head",
                                 named, (*key, "approach"))
            if seg is not None:
                return q_pre, seg
        back = self.cartesian(goal.group, q_goal, goal.pose, pre_pose, goal.tool, "head",
                              named, (*key, "approach-back"))
        if back is None:
            return q_pre, None
        before = self.w.get_positions(back.joints)
        clear = self.w.checker.is_valid(back.joints, back.points[-1])   # poses the arm there
        self.w.set_positions(back.joints, before)
        if not clear:   # the free motion could not end there
            return q_pre, None
        return back.points[-1], Path("head", back.joints, back.points[::-1].copy())

    def _plan(self, joints: list[str], q0: np.ndarray, q1: np.ndarray, key: tuple[Any, ...],
              pairs: list[tuple[str, str]], kind: str = "head") -> Plan:
        if float(np.max(np.abs(q1 - q0))) < SAME_Q:
            return Plan([Path(kind, joints, np.array([q0, q1]))], True)
        groups = [g for g in self.w.groups() if self.w.group_joints(g) == joints]
        b = bind(self.w, groups[0])
        ctx = self.w.checker.allowed(pairs) if pairs else contextlib.nullcontext()
        with ctx:
            r = plan_motion(b.problem, q0, q1, seed=derive_seed(self.seed, "simulate", *key),
                            settings=self.planner)
        self.w.set_positions(joints, q0)
        if not r.solved:
            return Plan([], True, f"re-planning the {kind} failed ({r.status.value}): "
                                  f"{r.message}")
        return Plan([Path(kind, joints, np.asarray(r.path))], True)

    def cartesian(self, group: str, q0: np.ndarray, pose0: PoseT, pose1: PoseT,
                  tool: tuple[str, str] | None, kind: str, named: frozenset[str],
                  key: tuple[Any, ...], step: float = 0.01) -> Path | None:
        """A straight tool motion from pose0 to pose1, IK seeded waypoint to waypoint so
        the arm never swings between solutions."""
        joints = self.w.group_joints(group)
        dist = float(np.linalg.norm(pose1[0] - pose0[0]))
        ang = angle_between(pose0[1], pose1[1])
        n = max(2, int(np.ceil(max(dist / step, ang / 0.05))))
        q = np.asarray(q0, dtype=float)
        out = [q]
        rng = self._rng(*key)
        pairs = touching(self.w, sorted(named), group)
        before = self.w.get_positions(joints)
        ctx = self.w.checker.allowed(pairs) if pairs else contextlib.nullcontext()
        with ctx:
            for k in range(1, n + 1):
                t = k / n
                pos = (1 - t) * pose0[0] + t * pose1[0]
                quat = slerp(pose0[1], pose1[1], t)
                sol = None
                for attempt in range(4):  # a nudge gets a straight arm out of its singularity
                    seed_q = q if attempt == 0 else q + rng.normal(0.0, 0.05, size=len(q))
                    r = ik(self.w, group, pos, quat, 0.003, 0.03, rng, tool=tool,
                           max_restarts=1, seed=seed_q, ignore=named)
                    if r.ok and r.q is not None and float(np.max(np.abs(r.q - q))) <= 0.35:
                        sol = np.asarray(r.q)
                        break
                if sol is None:
                    self.w.set_positions(joints, before)
                    return None
                q = sol
                out.append(q)
        self.w.set_positions(joints, before)
        return Path(kind, joints, np.array(out))

    # ------------------------------------------------------------------ tail
    def tail(self, step: Step, skill: Skill, group: str, named: frozenset[str]) -> Plan:
        joints = self.w.group_joints(group)
        planned = [Path.of(s) for s in step.segments if s.kind == "tail"]
        q_now = self.w.get_positions(joints)
        if not planned:
            return Plan([])
        if planned[0].joints == joints and float(np.max(np.abs(planned[0].points[0] - q_now))
                                                 ) < SAME_Q and self.free(planned, named):
            return Plan(planned)
        key = (step.index, "tail")
        paths: list[Path] = []
        q = q_now
        tail = skill.tail
        # what the belief has the hand inside where the skill left it (its margin of
        # observation noise around movable objects) the retreat may leave: the truth
        # check of every executed motion still stops a real collision
        named = named | self._movables_in_contact()
        if tail and tail.retreat and tail.retreat.distance > 0:
            d = np.asarray(tail.retreat.direction, dtype=float)
            d = d / (np.linalg.norm(d) or 1.0) * tail.retreat.distance
            tip = self.w.link_pose(self.w.tip_link(group))
            target = env.offset_pose(tip, tuple(d.tolist()), backwards=False)
            seg = self.cartesian(group, q, tip, target, None, "tail", named, (*key, "retreat"))
            if seg is None:  # not straight then: a planned motion to the retreat pose
                goal = Goal(group, None, target, 0.01, 0.1)  # free space: roughly there
                q_out = self._ik(goal, target, q, (*key, "retreat-ik"), named, True)
                res = None if q_out is None else self._plan(
                    joints, q, q_out, (*key, "retreat-plan"),
                    touching(self.w, sorted(named), group), "tail")
                if res is not None and res.ok:
                    seg = res.paths[0]
                elif not self.w.checker.is_valid(joints, q):
                    return Plan([], True, "the retreat is blocked or out of reach, and the "
                                          "hand is not clear where the skill left it")
                # else: the hand is already in free space; the next motion starts here
            if seg is not None:
                paths.append(seg)
                q = seg.points[-1]
        if tail and tail.then:
            named_q = self.w.named_configuration(tail.then)
            goal = np.array([named_q.get(j, float(v)) for j, v in zip(joints, q, strict=True)])
            self.w.set_positions(joints, q)
            # contacts with the step's objects stay allowed: with the world a little
            # elsewhere than planned, the retreat may end within their padding
            pairs = touching(self.w, sorted(named), group)
            res = self._plan(joints, q, goal, (*key, "then"), pairs, "tail")
            self.w.set_positions(joints, q_now)
            if not res.ok:
                return res
            paths += res.paths
        return Plan(paths, True)

    # ------------------------------------------------------------------ navigation
    def navigation(self, step: Step, goals: np.ndarray) -> Plan:
        """Keep the planned path if the robot is at its start, the first goal is its end
        and it is free; else plan to any of ``goals`` (x, y, yaw rows, preferred first)."""
        joints = self.w.group_joints("base")
        seg = Path.of(step.segments[0])
        q_now = self.w.get_positions(joints)
        end = seg.points[-1].copy()
        end[2] = float(np.angle(np.exp(1j * end[2])))
        goals = np.atleast_2d(goals)
        same_goal = float(np.max(np.abs(_wrap(goals[0] - end)))) < SAME_Q
        at_start = float(np.max(np.abs(_wrap(seg.points[0] - q_now)))) < SAME_Q
        if same_goal and at_start and self.free([seg], frozenset()):
            return Plan([seg])
        r = None
        for g in goals:  # in order of preference: the first reachable one
            r = navigate_base(self.w, g, seed=derive_seed(self.seed, "simulate", step.index,
                                                          "nav"), start=q_now)
            if r.solved:
                break
        if r is None or not r.solved or r.trajectory is None:
            return Plan([], True, f"re-planning the navigation failed ({r.status.value}): "
                                  f"{r.message}" if r is not None else "no goal")
        return Plan([Path("navigate", joints, np.asarray(r.trajectory.positions))], True)


def approach_offset(skill: Skill) -> tuple[float, float, float] | None:
    """The straight approach of a skill's head (grasp approach first), in the target
    frame: direction times distance."""
    a = skill.grasps.approach if skill.grasps is not None and skill.grasps.approach else (
        skill.head.approach if skill.head is not None else None)
    if a is None or a.distance <= 0:
        return None
    d = np.asarray(a.direction, dtype=float)
    d = d / (np.linalg.norm(d) or 1.0) * a.distance
    return (float(d[0]), float(d[1]), float(d[2]))


def _wrap(d: np.ndarray) -> np.ndarray:
    out = np.array(d, dtype=float)
    out[2] = float(np.angle(np.exp(1j * out[2])))
    return out
