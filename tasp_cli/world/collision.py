"""Collision checking: the validity hot path, contact queries, and blame.

Why this shape:
- :meth:`CollisionChecker.is_valid` is what OMPL calls millions of times. It is the
  raw loop of NOTES-deps (reset joints, move held objects, detect, read contacts of
  the robot and of each held object) with nothing added: the allowed-collision
  matrix and the collision roles already live in Bullet's broad phase (filters.py),
  so every contact read is a real one. :meth:`validity_fn` returns the loop as a
  closure bound to a joint list, for callers that want to skip even the lookup.
- :meth:`contacts` answers *what* collides (bodies, links, penetration depth), for
  blame and for messages. Contacts with a positive distance (Bullet reports points
  within its breaking threshold) and penetrations under ``TOL`` are not collisions.
- :meth:`blame` says which movable or articulated objects are in the way and whether
  removing one, or switching it to another static model, frees the query; fixed
  objects in contact are listed apart (they are no obstruction, docs/refinement.md).
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from tasp_cli.world import acm
from tasp_cli.world._pb import p

if TYPE_CHECKING:
    from tasp_cli.world.scene import World

#: Penetrations shallower than this (metres) are numerical touching, not collision.
TOL = 1e-5


@dataclass(frozen=True, order=True)
class Contact:
    """A colliding pair of links. ``body_a`` is the robot or a held object (the side that
    moves); ``depth`` > 0 is the penetration of the (padded) geometry, in metres."""

    body_a: str
    link_a: str
    body_b: str
    link_b: str
    depth: float


@dataclass(frozen=True)
class Blame:
    """Why a configuration is not free.

    ``blocking``: blame candidates (movable or articulated) in contact. ``sufficient``:
    those whose removal alone makes it free. ``clear_in``: for articulated blocking
    objects, the other static models in which that object no longer touches the robot
    (with ``frees``: those in which the whole query is free). ``fixed``: other objects in
    contact (walls); ``self_collision``: robot or held objects touching each other."""

    free: bool
    contacts: tuple[Contact, ...] = ()
    blocking: tuple[str, ...] = ()
    sufficient: tuple[str, ...] = ()
    clear_in: dict[str, tuple[str, ...]] = field(default_factory=dict)
    frees: dict[str, tuple[str, ...]] = field(default_factory=dict)
    fixed: tuple[str, ...] = ()
    self_collision: bool = False

    @property
    def blamable(self) -> bool:
        """Only candidates are in the way: changing them could free the query."""
        return not self.free and not self.fixed and not self.self_collision

    @property
    def obstructions(self) -> tuple[str, ...]:
        """Candidates whose removal or other static model alone frees the query."""
        return tuple(sorted(set(self.sufficient) | set(self.frees)))


class CollisionChecker:
    """Validity and contact queries on one :class:`World` (``world.checker``)."""

    def __init__(self, world: World) -> None:
        self.world = world
        self._fns: dict[tuple[str, ...], Callable[[Sequence[float]], bool]] = {}
        #: body -> the clearance (m) the robot and what it holds keep from it while
        #: nothing holds it (see :meth:`keep_clear`); empty in planning
        self.margins: dict[int, float] = {}

    def keep_clear(self, names: Iterable[str], margin: float) -> None:
        """Have the robot and what it holds keep ``margin`` from these objects while
        they are not held: a clearance between pairs, which padding (one body's
        growth, the same against everything, held or not) cannot express. Execution
        uses it for the objects it has only observed."""
        w = self.world
        for name in names:
            for geo in w.scene.get(name).bodies.values():
                self.margins[geo.body] = float(margin)
        self._fns.clear()

    # ------------------------------------------------------------------ hot path
    def validity_fn(self, joints: Sequence[str]) -> Callable[[Sequence[float]], bool]:
        """``valid(values) -> bool`` for these joints; sets them and checks."""
        w = self.world
        idx, cid, robot = w.joint_indices(joints), w.client, w.robot
        att = w._att_fast  # mutated in place by attach/detach: always current
        reset, detect = p.resetJointStatesMultiDof, p.performCollisionDetection
        contacts, link_state = p.getContactPoints, p.getLinkState
        mult, place = p.multiplyTransforms, p.resetBasePositionAndOrientation
        column = np.asarray
        tol = -TOL
        if self.margins:
            return self._valid_with_margins(idx, att)

        def valid(values: Sequence[float]) -> bool:
            # one C call builds the [[v], ...] pybullet wants (a comprehension over a
            # numpy array cost a third of the reset)
            reset(robot, idx, column(values, dtype=float).reshape(-1, 1).tolist(),
                  physicsClientId=cid)
            for body, tip, gp, gq in att:
                ls = link_state(robot, tip, computeForwardKinematics=1, physicsClientId=cid)
                pos, orn = mult(ls[4], ls[5], gp, gq)
                place(body, pos, orn, physicsClientId=cid)
            detect(physicsClientId=cid)
            for c in contacts(bodyA=robot, physicsClientId=cid):
                if c[8] < tol:
                    return False
            for body, _, _, _ in att:
                for c in contacts(bodyA=body, physicsClientId=cid):
                    if c[8] < tol:
                        return False
            return True

        return valid

    def _valid_with_margins(self, idx: list[int], att: list[Any]
                            ) -> Callable[[Sequence[float]], bool]:
        """The validity loop, then the clearances of :attr:`margins`."""
        w = self.world
        cid, robot, tol = w.client, w.robot, -TOL

        def valid(values: Sequence[float]) -> bool:
            p.resetJointStatesMultiDof(robot, idx, np.asarray(values, dtype=float)
                                       .reshape(-1, 1).tolist(), physicsClientId=cid)
            for body, tip, gp, gq in att:
                ls = p.getLinkState(robot, tip, computeForwardKinematics=1,
                                    physicsClientId=cid)
                pos, orn = p.multiplyTransforms(ls[4], ls[5], gp, gq)
                p.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=cid)
            p.performCollisionDetection(physicsClientId=cid)
            for a in (robot, *(x[0] for x in att)):
                for c in p.getContactPoints(bodyA=a, physicsClientId=cid):
                    if c[8] < tol:
                        return False
            return not self.too_close()

        return valid

    def too_close(self) -> list[tuple[int, int, int, int, float]]:
        """Pairs (robot or held body, link, margin body, link, distance) closer than the
        margin body's clearance, contacts the pair filter allows left out."""
        w = self.world
        cid, robot = w.client, w.robot
        held = set(w.held_bodies())
        movers = {robot, *held}
        out = []
        for body, margin in self.margins.items():
            if body in held:
                continue
            boxes = [p.getAABB(body, k, physicsClientId=cid)
                     for k in range(-1, p.getNumJoints(body, physicsClientId=cid))]
            lo = np.min([b[0] for b in boxes], axis=0)
            hi = np.max([b[1] for b in boxes], axis=0)
            near = p.getOverlappingObjects([v - margin for v in lo], [v + margin for v in hi],
                                           physicsClientId=cid) or []
            for a in {b for b, _ in near if b in movers}:
                for c in p.getClosestPoints(a, body, margin, physicsClientId=cid):
                    if c[8] < margin and not w.pairs.allowed((a, c[3]), (body, c[4])):
                        out.append((a, c[3], body, c[4], float(c[8])))
        return out

    def is_valid(self, joints: Sequence[str], values: Sequence[float]) -> bool:
        """Set ``joints`` to ``values`` (held objects follow) and say whether the robot is
        free of collisions with the world, itself and what it holds."""
        key = tuple(joints)
        fn = self._fns.get(key)
        if fn is None:
            fn = self._fns[key] = self.validity_fn(key)
        return fn(values)

    # ------------------------------------------------------------------ contacts
    def contacts(self, ignore: frozenset[str] = frozenset()) -> list[Contact]:
        """Collisions at the current state, deepest point per link pair, sorted."""
        w = self.world
        cid, robot = w.client, w.robot
        held = w.held_bodies()
        margins = self.margins
        p.performCollisionDetection(physicsClientId=cid)
        deepest: dict[tuple[int, int, int, int], float] = {}
        for a in [robot, *held]:
            for c in p.getContactPoints(bodyA=a, physicsClientId=cid):
                if c[8] >= -TOL:
                    continue
                ba, la, bb, lb = c[1], c[3], c[2], c[4]
                if ba != robot and bb == robot:
                    continue  # already read from the robot's side
                if ba in held and bb in held and held.index(bb) < held.index(ba):
                    continue
                if ba == bb and la > lb:
                    la, lb = lb, la
                key = (ba, la, bb, lb)
                deepest[key] = max(deepest.get(key, 0.0), -c[8])
        for ba, la, bb, lb, dist in self.too_close() if margins else ():
            key = (ba, la, bb, lb)
            deepest[key] = max(deepest.get(key, 0.0), self.margins[bb] - dist)
        out = []
        for (ba, la, bb, lb), depth in deepest.items():
            na, nb = w.name_of(ba), w.name_of(bb)
            if na in ignore or nb in ignore:
                continue
            out.append(Contact(na, w.link_name(ba, la), nb, w.link_name(bb, lb), depth))
        return sorted(out)

    def touched(self, contacts: Iterable[Contact]) -> list[str]:
        """What ``contacts`` touch beyond the robot side (the robot and what it holds),
        each name once, first seen first: the objects to blame for them."""
        w = self.world
        robot_side = {w.robot_name, *w.attached()}
        return list(dict.fromkeys(n for c in contacts for n in (c.body_a, c.body_b)
                                  if n not in robot_side))

    def contacts_at(self, joints: Sequence[str], values: ArrayLike,
                    ignore: frozenset[str] = frozenset()) -> list[Contact]:
        self.world.set_positions(joints, values)
        return self.contacts(ignore)

    @contextlib.contextmanager
    def allowed(self, pairs: Iterable[tuple[str, str]]) -> Iterator[None]:
        """Allow contacts between pairs of named things (objects, the robot, robot
        links) inside the block: a tool pressed on its target, fingers on a table."""
        w = self.world
        keys = w.pairs.allow([kp for a, b in pairs for kp in acm.body_pairs(w, a, b)])
        try:
            yield
        finally:
            w.pairs.release(keys)

    def grasping(self, obj: str, group: str) -> contextlib.AbstractContextManager[None]:
        """Allow ``obj`` to touch ``group``'s hand inside the block (reaching a grasp on
        an object not yet attached); the same links as :meth:`World.attach` allows."""
        return self.allowed([(obj, link) for link in self.world.hand_links(group)])

    # ------------------------------------------------------------------ segments
    def first_collision(self, joints: Sequence[str], q0: ArrayLike, q1: ArrayLike,
                        step: float = 0.01) -> tuple[float, list[Contact]] | None:
        """Walk the straight joint-space segment q0 -> q1 in steps of at most ``step``
        (max-norm, radians or metres); the first colliding fraction and its contacts,
        or None if the whole segment is free."""
        a, b = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
        n = max(1, int(np.ceil(np.max(np.abs(b - a)) / step)))
        for i in range(n + 1):
            t = i / n
            if not self.is_valid(joints, a + t * (b - a)):
                return t, self.contacts()
        return None

    # ------------------------------------------------------------------ blame
    def overlapping(self, boxes: Iterable[tuple[ArrayLike, ArrayLike]],
                    names: Iterable[str] | None = None, *, margin: float = 0.0,
                    all_models: bool = True) -> list[str]:
        """Objects (default: the blame candidates) whose AABB, in the current or, with
        ``all_models``, any static model, overlaps one of ``boxes``: the cheap pre-filter
        of blame, also for queries that are not one configuration (a swept box, a
        failed path's bounding boxes)."""
        w = self.world
        bl = [np.asarray(b[0], dtype=float) - margin for b in boxes]
        bh = [np.asarray(b[1], dtype=float) + margin for b in boxes]
        if not bl:
            return []
        lo_b, hi_b = np.array(bl), np.array(bh)
        out = []
        for name in (w.movable_or_articulated() if names is None else names):
            models = w.models(name) if all_models and w.model_of(name) else [None]
            for m in models:
                lo, hi = w.aabb(name, m)
                if np.any(np.all((lo <= hi_b) & (hi >= lo_b), axis=1)):
                    out.append(name)
                    break
        return out

    def blame(self, joints: Sequence[str], values: ArrayLike,
              candidates: list[str] | None = None) -> Blame:
        """Blame at a configuration: see :class:`Blame`. Candidates default to the
        world's movable and articulated objects, pre-filtered by AABB overlap with the
        robot and what it holds; the world's state is unchanged on return (apart from
        ``joints``, left at ``values``)."""
        w = self.world
        w.set_positions(joints, values)
        contacts = self.contacts()
        if not contacts:
            return Blame(free=True)
        robot_side = {w.robot_name, *w.attached()}
        boxes = w.robot_link_aabbs() + [w.aabb(h) for h in w.attached()]
        pool = [c for c in (w.movable_or_articulated() if candidates is None else candidates)
                if c not in robot_side]
        cands = set(self.overlapping(boxes, pool))
        touched = {n for c in contacts for n in (c.body_a, c.body_b)} - robot_side
        blocking = tuple(sorted(touched & cands))
        sufficient = tuple(x for x in blocking
                           if all(x in (c.body_a, c.body_b) for c in contacts))
        clear_in: dict[str, tuple[str, ...]] = {}
        frees: dict[str, tuple[str, ...]] = {}
        for x in blocking:
            others = [m for m in w.models(x) if m != w.model_of(x)]
            if not others:
                continue
            snap = w.snapshot()
            clear, free = [], []
            for m in others:
                w.set_model(x, m)
                now = self.contacts()
                if not any(x in (c.body_a, c.body_b) for c in now):
                    clear.append(m)
                    if not now:
                        free.append(m)
            w.restore(snap)
            if clear:
                clear_in[x] = tuple(clear)
            if free:
                frees[x] = tuple(free)
        return Blame(
            free=False, contacts=tuple(contacts), blocking=blocking, sufficient=sufficient,
            clear_in=clear_in, frees=frees,
            fixed=tuple(sorted(touched - set(w.movable_or_articulated()))),
            self_collision=any(c.body_a in robot_side and c.body_b in robot_side
                               for c in contacts))
