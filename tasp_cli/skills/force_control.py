"""The ``force_control`` skill class: Erase, pressing a held tool on a surface.

:func:`wipe` presses the held tool's frame (the eraser's felt, the step's ``tool``)
onto the surface (the object ``params.surface`` names the parameter of, else the one
bound object that is neither the tool nor a place) at a target ``normal_force`` (N) and
sweeps it over the surface in rows, boustrophedon, while an admittance loop on the
measured normal force (summed from the contact points between tool and surface) sets how
deep the tool is commanded into the surface. The simulator marks cells covered only
while the force is in ``force_band``; the skill succeeds when the covered fraction
reaches ``coverage``, then moves the tool to where its termination envelope says it ends.

Why a contact search: the tool's face is where the perceived grasp puts it, which may
be centimetres off; when the force leaves its band for a few control steps the wipe
presses again where it is, and when the commanded depth saturates without reaching the
band it shifts along the surface normal (up to SEARCH) until the force is in band.

Why strokes: a 6-DoF arm holding a tool square to a 0.8 m board runs into its wrist
limits somewhere on it, and which IK branch reaches which part depends on where the
base stands. So the sweep is planned before the tool touches the board: each row
becomes one or more strokes, each on the IK branch that reaches the longest stretch of
it (branches found for earlier rows are tried first); between strokes on different
branches the tool backs off the surface, the arm changes configuration in free space
and comes back, every motion checked for collisions. The tool may turn about its own
normal (a pad does not care), which the IK spends keeping the wrist off its limits.
What no branch reaches is left out, and the coverage check says if that was enough.

Params (the manifest's ``implementation.params``): ``normal_force`` (15),
``force_band`` ([8, 25]), ``rows`` (at least this many rows; more if the tool's
footprint needs them), ``coverage`` (0.9), ``speed`` (m/s, 0.4), ``rate`` (Hz, 30).
Conventions: the surface object's frame has its origin on the surface with +x out of
it (the board of the Spot manifest); the tool frame's +x points out of the tool.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from tasp_cli.skills.protocol import SkillContext, SkillOutcome
from tasp_cli.skills.wipe_end import finish
from tasp_cli.skills.wipe_loop import WipeLoop
from tasp_cli.skills.wipe_plan import (
    JUMP,
    Point,
    Stroke,
    StrokePlanner,
    densify,
    footprint,
    pattern,
    rows_for,
    same_base,
)
from tasp_cli.world.transforms import as_pose, compose, invert, quat_to_matrix

#: Commanded depth limits, m (negative: off the surface).
DEPTH = (-0.01, 0.015)
#: Gain of the force loop, m per N per control step (for a pad of a few kN/m).
KP = 1.5e-4
#: How far the tool backs off the surface to change arm configuration, m.
CLEARANCE = 0.12
#: How closely a lift follows its line once the tool is off the surface, m (on it: 2 mm).
AIR_TOL = 0.01
#: How far the search for contact may shift the commanded depth along the surface
#: normal beyond DEPTH, m (the tool's face is only where the perceived grasp puts it),
#: and the shift per search step.
SEARCH = 0.04
SEARCH_STEP = 0.004
#: Control steps out of the force band in a row before the wipe stops to re-acquire
#: contact where it is.
OUT_OF_BAND = 4


#: Why a relocation did not start: nothing moved, so the wipe leaves that stroke out.
NO_WAY = "the arm cannot back off the surface to change configuration"


class _Wiper(StrokePlanner):
    def __init__(self, ctx: SkillContext, board: str) -> None:
        p = ctx.params
        self.ctx, self.board = ctx, board
        self.target = float(p.get("normal_force", 15.0))
        self.band = tuple(float(v) for v in p.get("force_band", (0.5 * self.target,
                                                               1.5 * self.target)))
        self.goal = float(p.get("coverage", 0.9))
        self.rate = float(p.get("rate", 30.0))
        self.step = float(p.get("speed", 0.4)) / self.rate
        assert ctx.tool is not None and ctx.group is not None
        self.tool, self.group = ctx.tool, ctx.group
        self.joints = ctx.joints(self.group)
        self.surface = ctx.object_pose(board)
        self.start = ctx.tool_pose(self.group, self.tool)
        lo, hi = ctx.extent(board)
        self.face = float(hi[0])
        foot = footprint(ctx, self.tool, self.surface, self.start)
        self.rows, horizontal = rows_for(hi - lo, foot, int(p.get("rows", 1)))
        self.pattern = pattern(lo, hi, foot, self.rows, horizontal)
        here = self.plane(self.start)
        if math.dist(here, self.pattern[-1]) < math.dist(here, self.pattern[0]):
            self.pattern = self.pattern[::-1]      # start at the row nearest the tool
        end = ctx.termination if ctx.termination is not None else self.start
        self.end = self.plane(end)
        self.loop = WipeLoop(ctx.positions(self.joints), DEPTH[0])
        self.known: list[np.ndarray] = []          # branches found so far
        try:
            self.base_joints = ctx.joints("base")
        except KeyError:
            self.base_joints = []
        self.base0 = ctx.positions(self.base_joints) if self.base_joints else None
        self.plan_base: np.ndarray | None = None   # the base IK assumes (None: as it is)
        self.along = quat_to_matrix(self.surface[1])[:2, 1]  # the surface's y, in the world

    def plane(self, pose: Any) -> Point:
        local = compose(invert(self.surface), pose)[0]
        return float(local[1]), float(local[2])

    def pose_at(self, pt: Point, depth: float) -> Any:
        d = depth + self.loop.bias
        return compose(self.surface, as_pose((self.face - d, pt[0], pt[1])))[0], \
            self.start[1]

    def ik(self, pt: Point, depth: float, seed: np.ndarray, tol: float = 0.002
           ) -> np.ndarray | None:
        """An arm configuration for the tool at ``pt``, or None when none near ``seed``
        is free: IK knows nothing of the walls around the surface, and under pose noise
        the planned branch can put the elbow into one, so strokes are planned (and
        followed) only through configurations that hit nothing but the step's objects."""
        sol = self.ctx.ik(self.group, self.pose_at(pt, depth), tool=self.tool, seed=seed,
                          tol_xyz=tol, tol_rpy=0.05, free_roll=True, base=self.plan_base)
        if sol is None:
            return None
        if self.plan_base is not None and self.base_joints:
            hit = self.ctx.collides([*self.base_joints, *self.joints],
                                    np.concatenate([self.plan_base, sol]))
        else:
            hit = self.ctx.collides(self.joints, sol)
        if hit:
            self.loop.blocked += 1
            self.loop.blocked_by.update(hit)
            return None
        return sol

    def track(self, points: list[Point], q: np.ndarray, depth: float = 0.0,
              jump: float = JUMP) -> list[np.ndarray]:
        """Joint values along the points from ``q``, continuous, as far as they go."""
        out: list[np.ndarray] = []
        for pt in points:
            sol = self.ik(pt, depth, q)
            if sol is None or float(np.max(np.abs(sol - q))) > jump:
                break
            out.append(sol)
            q = sol
        return out

    # ------------------------------------------------------------------ motion
    def go(self, pt: Point, seed: np.ndarray) -> str | None:
        """One control step to ``pt`` at the commanded depth: '' when done, None when
        the arm cannot get there from where it is (skipped). A configuration that would
        hit something is checked before anything moves, so it is skipped like an
        unreachable one: under pose noise the surface can sit where a few of the planned
        points put the elbow into a wall, and the rest of the surface is still wiped."""
        for s in (seed, self.loop.q):
            sol = self.ik(pt, self.loop.depth, s)
            if sol is not None and float(np.max(np.abs(sol - self.loop.q))) <= JUMP:
                m = self.ctx.drive(self.joints, sol, 1.0 / self.rate)
                if m.ok:
                    self.loop.q = sol
                    return ""
                self.loop.blocked += 1
                self.loop.blocked_by.update(m.hit)
        return None

    def regulate(self) -> float:
        """Admittance: the commanded depth moves with the force error (integral action on
        the force, no separate integrator to wind up between strokes)."""
        force = self.ctx.normal_force(self.tool[0], self.board)
        self.loop.depth = float(np.clip(self.loop.depth + KP * (self.target - force), *DEPTH))
        return force

    def wipe_at(self, pt: Point, seed: np.ndarray) -> str:
        self.regulate()
        why = self.go(pt, seed)
        if why is None:
            self.loop.missed += 1
            return ""
        if why:
            return why
        force = self.ctx.normal_force(self.tool[0], self.board)
        self.loop.steps += 1
        self.loop.force_sum += force
        if self.band[0] <= force <= self.band[1]:
            self.loop.in_band += 1
            self.loop.out_run = 0
            self.loop.covered = self.ctx.mark_coverage(self.tool[0], self.board)
            return ""
        self.loop.out_run += 1
        if self.loop.out_run >= OUT_OF_BAND:   # lost contact (or pressing too hard)
            self.loop.reacquired += 1
            self.loop.out_run = 0
            return self.press(pt, self.loop.q)
        return ""

    def press(self, pt: Point, seed: np.ndarray) -> str:
        """Press in place until the force is in its band (each reading after a physics
        step: contact forces exist only once the physics has solved them). When the
        commanded depth saturates without reaching the band, the surface is not where
        the tool believes it is: the search shifts the depth along the surface normal
        (into it with too little force, out of it with too much), up to SEARCH."""
        unreachable = 0
        for _ in range(int(4 * self.rate)):
            why = self.go(pt, seed)
            if why:
                return why
            if why is None:
                # the arm cannot take the tool to the commanded depth here: that is the
                # arm's reach, not a surface elsewhere, so the search must not go deeper
                unreachable += 1
                if unreachable >= OUT_OF_BAND:
                    self.loop.missed += 1
                    return ""
                continue
            unreachable = 0
            force = self.regulate()
            if self.band[0] <= force <= self.band[1]:
                return ""
            low, high = force < self.band[0], force > self.band[1]
            if low and self.loop.depth >= DEPTH[1] and self.loop.bias < SEARCH:
                self.loop.bias = min(SEARCH, self.loop.bias + SEARCH_STEP)
            elif high and self.loop.depth <= DEPTH[0] and self.loop.bias > -SEARCH:
                self.loop.bias = max(-SEARCH, self.loop.bias - SEARCH_STEP)
        return ""

    def _lift(self, pt: Point, q: np.ndarray, depth: float) -> list[np.ndarray]:
        """Joint values backing the tool off the surface from ``depth`` at ``pt``, 1 cm
        at a time, to CLEARANCE (or as far as the arm continuously goes). Off the
        surface a wider turn per centimetre is allowed than along it (no contact to
        keep; the motion is still interpolated and checked) when the arm, at the edge
        of its reach, needs one."""
        n = max(2, math.ceil((CLEARANCE + depth) / 0.01))
        best: list[np.ndarray] = []
        for jump in (JUMP, 2 * JUMP):
            out: list[np.ndarray] = []
            qq = q
            for k in range(1, n + 1):
                d = depth - (CLEARANCE + depth) * k / n
                # off the surface the tool need not be where it would press: a wrist
                # pinned at its limit leaves it a few millimetres off the line
                sol = self.ik(pt, d, qq, AIR_TOL if d < 0 else 0.002)
                if sol is None or float(np.max(np.abs(sol - qq))) > jump:
                    break
                out.append(sol)
                qq = sol
            if len(out) > len(best):
                best = out
            if len(best) == n:
                break
        return best

    def relocate(self, here: Point, there: Point, q_there: np.ndarray, depth: float,
                 base: np.ndarray | None = None) -> str:
        """Back off, change configuration in free space (and step the base to ``base``),
        come back to ``depth`` over ``there`` on the branch of ``q_there`` (every motion
        checked)."""
        ctx = self.ctx
        self.plan_base = None
        up = self._lift(here, self.loop.q, self.loop.depth)
        self.plan_base = base
        down = self._lift(there, q_there, depth)
        self.plan_base = None
        if len(up) < 3 or len(down) < 3:
            return NO_WAY
        m = ctx.move(self.joints, np.array([self.loop.q, *up]))
        if m.ok and base is not None and self.base_joints:
            now = ctx.positions(self.base_joints)
            n = max(2, int(np.ceil(float(np.max(np.abs(base - now))) / 0.02)))
            m = ctx.move(self.base_joints, np.linspace(now, base, n))
        for path in (np.linspace(up[-1], down[-1], max(2, int(np.ceil(float(np.max(np.abs(
                     down[-1] - up[-1]))) / 0.02)))), np.array([*down[::-1], q_there])):
            if not m.ok:
                break
            m = ctx.move(self.joints, path)
        if not m.ok:
            return f"changing arm configuration {m.message}"
        self.loop.q, self.loop.depth = np.asarray(q_there), depth
        return ""

    # ------------------------------------------------------------------ the skill
    def run(self) -> SkillOutcome:
        strokes = self._strokes = self.plan()
        if not strokes:
            return self._fail(f"no arm configuration reaches {self.board} with the tool "
                              "square to it")
        loop = self.loop
        here = self.plane(self.start)
        done: Stroke | None = None       # the last stroke wiped
        for i, st in enumerate(strokes):
            why = self._reach(i, st, done, here)
            if why == NO_WAY:            # nothing moved: leave the stroke out
                loop.skipped += 1
                continue
            if why:
                return self._fail(why)
            for pt, s in zip(st.points, st.seeds, strict=True):
                if why := self.wipe_at(pt, s):
                    return self._fail(why)
            done = st
            # where the tool is, not where the stroke meant to end: points the arm could
            # not follow are skipped (missed), and a lift from a stale point asks IK for a
            # pose far from the arm's (seen 28 cm away under perturbation)
            here = self.plane(self.ctx.tool_pose(self.group, self.tool))
            if loop.covered >= self.goal:
                break
        if why := finish(self, here):
            return self._fail(why)
        data = self.loop.data(self.rows)
        if loop.covered < self.goal:
            return SkillOutcome.failure(f"covered {loop.covered:.0%} of {self.board}, below "
                                        f"{self.goal:.0%}: {self.loop.shortfall()}", **data)
        return SkillOutcome.success(f"covered {loop.covered:.0%} of {self.board} at a mean "
                                    f"{data['mean_force']} N", **data)

    def _reach(self, i: int, st: Stroke, done: Stroke | None, here: Point) -> str:
        """Bring the tool to the start of stroke ``i`` and press: along the surface when
        it joins the stroke wiped last, else off the surface and back (NO_WAY when the
        arm cannot leave or reach the surface there: nothing moved)."""
        loop = self.loop
        if done is None:
            lead = densify([here, st.points[0]], self.step)
            got = self.track(lead, loop.q, DEPTH[0])
            if len(got) == len(lead) and float(np.max(np.abs(got[-1] - st.seeds[0]))) <= JUMP:
                for pt, s in zip(lead, got, strict=True):
                    if why := self.go(pt, s):
                        return why
            elif why := self.relocate(here, st.points[0], st.seeds[0], DEPTH[0], st.base):
                return why
        elif st.joined and done is self._previous(st) and same_base(st.base, done.base):
            for pt in densify([here, st.points[0]], self.step)[1:]:
                if why := self.wipe_at(pt, loop.q):
                    return why
            return ""
        else:
            target = st.base if st.base is not None else self.base0
            moved = not same_base(done.base, st.base)
            if why := self.relocate(here, st.points[0], st.seeds[0], DEPTH[0],
                                    target if moved else None):
                return why
        return self.press(st.points[0], st.seeds[0])

    def _previous(self, st: Stroke) -> Stroke | None:
        k = self._strokes.index(st)
        return self._strokes[k - 1] if k > 0 else None

    def _fail(self, why: str) -> SkillOutcome:
        return SkillOutcome.failure(why, **self.loop.data(self.rows))


def wipe(ctx: SkillContext) -> SkillOutcome:
    if ctx.tool is None or ctx.group is None:
        return SkillOutcome.failure("force control needs a held tool frame and an arm")
    board = _surface(ctx)
    if board is None:
        return SkillOutcome.failure("force control cannot tell which object is the surface: "
                                    "name its parameter in the implementation's params "
                                    "(surface: PARAM)")
    wiper = _Wiper(ctx, board)
    wiper.loop.covered = ctx.coverage(board)
    return wiper.run()


def _surface(ctx: SkillContext) -> str | None:
    """The object the tool works on: the parameter ``params.surface`` names, else the one
    object bound to the skill that is neither the held tool nor a place (the skill's
    types decide, never the parameter's name)."""
    key = ctx.params.get("surface")
    if key is not None:
        return ctx.args.get(str(key))
    held = ctx.tool[0] if ctx.tool else None
    named = getattr(ctx, "named", None)
    found = sorted({v for v in ctx.args.values()
                    if v != held and (named is None or v in named)})
    return found[0] if len(found) == 1 else None


