"""Demonstrations seen from candidate frames: which effector, relative to which frame.

A skill's envelope speaks of an *effector* (a group's tip, or a frame on a held tool
named by a parameter) *relative to a reference* (an object a parameter names, or one
of its named frames). Demonstrations record world poses only; this module turns
them into the relative poses every candidate pairing would give, so the fit can keep
the pairing under which the successful starts agree best.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tasp_cli.demos.format import Demonstration, PoseRec, StateRec
from tasp_cli.world.transforms import PoseT, as_pose, compose, invert, planar, yaw_quat


@dataclass(frozen=True)
class Effector:
    """What is positioned: ``group``'s tip, or frame ``tool[1]`` of the object bound to
    parameter ``tool[0]`` (held by that group)."""

    group: str
    tool: tuple[str, str] | None = None

    def label(self) -> str:
        return f"{self.group} tip" if self.tool is None else f"{self.tool[0]}.{self.tool[1]}"


@dataclass(frozen=True)
class Reference:
    """The frame a target is given in: parameter ``param``'s object, or its ``frame``."""

    param: str
    frame: str | None = None

    def label(self) -> str:
        return self.param if self.frame is None else f"{self.param}.{self.frame}"


def _pose(rec: PoseRec) -> PoseT:
    return as_pose(rec.xyz, rec.quat)


def effector_pose(state: StateRec, demo: Demonstration, eff: Effector) -> PoseT | None:
    if eff.tool is None:
        tip = state.tip(eff.group)
        return _pose(tip) if tip is not None else None
    obj = state.object(demo.args.get(eff.tool[0], ""))
    frame = obj.frame(eff.tool[1]) if obj is not None else None
    return _pose(frame) if frame is not None else None


def reference_pose(state: StateRec, demo: Demonstration, ref: Reference) -> PoseT | None:
    obj = state.object(demo.args.get(ref.param, ""))
    if obj is None:
        return None
    if ref.frame is None:
        return _pose(obj)
    frame = obj.frame(ref.frame)
    return _pose(frame) if frame is not None else None


def candidates(demos: list[Demonstration], params: list[str], groups: list[str]
               ) -> tuple[list[Effector], list[Reference]]:
    """Effectors and references every successful start has. Why tools come first and
    alone: a held object with named frames that a parameter names is what the skill
    works with (the eraser's felt), and the tip is then only where the hand is."""
    first = demos[0]
    held = [(p, o) for p in params if (o := first.start.object(first.args.get(p, "")))
            is not None and o.held_by is not None]
    tools = [Effector(o.held_by or "", (p, f.name)) for p, o in held for f in o.frames]
    effs = tools or [Effector(g) for g in groups]
    refs: list[Reference] = []
    held_names = {p for p, _ in held}
    for p in params:
        obj = first.start.object(first.args.get(p, ""))
        if obj is None or p in held_names:
            continue
        refs.append(Reference(p))
        refs.extend(Reference(p, f.name) for f in obj.frames)

    def everywhere(e: Effector | Reference) -> bool:
        f = effector_pose if isinstance(e, Effector) else reference_pose
        return all(f(d.start, d, e) is not None for d in demos)  # type: ignore[arg-type]

    return [e for e in effs if everywhere(e)], [r for r in refs if everywhere(r)]


def relative_starts(demos: list[Demonstration], eff: Effector, ref: Reference
                    ) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) positions and (N, 4) quaternions of the effector in the reference at
    each demonstration's start."""
    pos, quat = [], []
    for d in demos:
        e, r = effector_pose(d.start, d, eff), reference_pose(d.start, d, ref)
        assert e is not None and r is not None
        rel = compose(invert(r), e)
        pos.append(rel[0])
        quat.append(rel[1])
    return np.array(pos), np.array(quat)


def displacements(demos: list[Demonstration], eff: Effector) -> tuple[np.ndarray, np.ndarray]:
    """The effector's end pose in its start frame (termination given the initiation)."""
    pos, quat = [], []
    for d in demos:
        a, b = effector_pose(d.start, d, eff), effector_pose(d.end, d, eff)
        if a is None or b is None:
            continue
        rel = compose(invert(a), b)
        pos.append(rel[0])
        quat.append(rel[1])
    return np.array(pos).reshape(-1, 3), np.array(quat).reshape(-1, 4)


def base_in(demos: list[Demonstration], param: str) -> np.ndarray:
    """(N, 3) base x, y, yaw in the planar frame of the parameter's object at start."""
    out = []
    for d in demos:
        obj = d.start.object(d.args.get(param, ""))
        assert obj is not None and d.start.base is not None
        x, y, yaw = planar(_pose(obj))
        ref = (np.array([x, y, 0.0]), yaw_quat(yaw))
        bx, by, byaw = d.start.base
        rel = compose(invert(ref), (np.array([bx, by, 0.0]), yaw_quat(byaw)))
        out.append(planar(rel))
    return np.array(out)


def swept_points(demos: list[Demonstration], ref: Reference) -> tuple[np.ndarray, np.ndarray]:
    """Every swept tip and held-object position (and the start and end tips), in the
    reference at each start, with how far along its run's tip path each was taken
    (0 to 1, by path length: runs of one skill keep different paces, not different
    paths)."""
    pts, when = [], []
    for d in demos:
        r = reference_pose(d.start, d, ref)
        if r is None:
            continue
        inv = invert(r)
        steps = [list(d.start.tips), *[[*s.tips, *s.held] for s in d.sweep],
                 list(d.end.tips)]
        tip = [np.array(recs[0].xyz) if recs else np.zeros(3) for recs in steps]
        run = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(tip, axis=0),
                                                              axis=1))])
        frac = run / run[-1] if run[-1] > 1e-9 else np.linspace(0.0, 1.0, len(run))
        for f, recs in zip(frac, steps, strict=True):
            for rec in recs:
                pts.append(compose(inv, _pose(rec))[0])
                when.append(f)
    return np.array(pts).reshape(-1, 3), np.array(when)


def effector_path(d: Demonstration, eff: Effector) -> list[np.ndarray]:
    """The effector's positions over the sweep (and at the end), in its start frame. A
    tool frame is carried by its object's swept pose (its offset taken at the start)."""
    start = effector_pose(d.start, d, eff)
    if start is None:
        return []
    inv = invert(start)
    local = None
    if eff.tool is not None:
        obj = d.start.object(d.args.get(eff.tool[0], ""))
        if obj is None:
            return []
        local = compose(invert(_pose(obj)), start)
    out = []
    for s in d.sweep:
        if eff.tool is None:
            tip = next((t for t in s.tips if t.group == eff.group), None)
            pose = _pose(tip) if tip is not None else None
        else:
            held = next((o for o in s.held if o.name == d.args.get(eff.tool[0])), None)
            pose = compose(_pose(held), local) if held is not None and local else None
        if pose is not None:
            out.append(compose(inv, pose)[0])
    end = effector_pose(d.end, d, eff)
    if end is not None:
        out.append(compose(inv, end)[0])
    return out
