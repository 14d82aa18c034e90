"""Placing steps at execution: the placed object's own target, and other placements.

Why apart from the runner: a placement is the one target whose meaning changes with
the grasp (the plan's tip pose puts the object where it should go only through the
planned grasp), and the one whose envelope offers a whole surface of alternatives.
"""

from __future__ import annotations

import numpy as np

from tasp_cli.simulate.executor import SkillCall
from tasp_cli.simulate.targets import Goal
from tasp_cli.world.scene import World
from tasp_cli.world.transforms import compose, quat_to_matrix


def placement_goal(goal: Goal, call: SkillCall, belief: World, plan_w: World) -> Goal:
    """A placing step's tip target as a target for the object it puts down.

    The plan put the tip where the planned grasp puts the object at its placement;
    a physical grasp is never exactly the planned one (the jaws close where they
    meet the object), so reaching the planned tip pose would set the object down
    off its placement, by as much as the grasp is off, into its neighbours. The
    object's own target (the tip target composed with the planned grasp), reached
    through the grasp the robot perceives, puts it where the plan cleared room."""
    placed = [c["object"] for c in call.changes if c["kind"] == "detach" and c.get("onto")]
    if goal.tool is not None or len(placed) != 1:
        return goal
    obj = placed[0]
    if belief.attached().get(obj) != goal.group or \
            plan_w.attached().get(obj) != goal.group:
        return goal
    grasp = plan_w.grasp_of(obj)
    rot = quat_to_matrix(grasp[1]).T
    return Goal(goal.group, (obj, ""), compose(goal.pose, grasp), goal.tol_xyz,
                goal.tol_rpy, approach_in=rot)


#: How far a placement may be moved when the planned one cannot be reached (m): a
#: physical grasp is off the planned one by up to a centimetre or two, which can put
#: the hand where the plan left the object only a centimetre of room; and a support
#: displaced towards a fixed arm can bring the planned placement inside the arm's
#: reach from above (closer to its base than it can fold), which only 5-8 cm further
#: out gets back.
PLACEMENT_SHIFTS = (0.015, 0.03, 0.05, 0.08)


def placement_shifts(goal: Goal, turns: int = 8) -> list[Goal]:
    """A placement target moved on its support, nearest first: ``turns`` directions at
    the first distance, the four axes at each further one. The envelope of a placing skill is
    any resting pose on the support (``on``), so these are other poses of it; the skill
    checks that the object rests on the support."""
    if goal.tool is None or goal.tool[1]:
        return []
    out: list[Goal] = []
    for k, r in enumerate(PLACEMENT_SHIFTS):
        n = turns if k == 0 else 4
        for j in range(n):
            a = 2 * np.pi * j / n
            pos = goal.pose[0] + np.array([r * np.cos(a), r * np.sin(a), 0.0])
            out.append(Goal(goal.group, goal.tool, (pos, goal.pose[1]), goal.tol_xyz,
                            goal.tol_rpy, approach_in=goal.approach_in))
    return out
