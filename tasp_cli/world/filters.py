"""Which bodies Bullet pairs up at all: collision groups and allowed pairs.

Why in Bullet and not in Python: a pair that is filtered in the broad phase costs
nothing per check, while a pair that reaches Python costs a contact read and a test.
Three groups say who can meet whom:

- ``ROBOT``: every robot link; meets everything.
- ``HELD``: an attached object; meets everything.
- ``WORLD``: a free object; meets the robot and held objects only, so objects resting
  on each other (an eraser in a drawer) never produce contacts.
- an inactive static model is in no group and meets nothing.

Allowed pairs (adjacent links, an object on its support, the gripper on the held
object, a tool pressed on its target) are switched off pair by pair with
``setCollisionFilterPair``; a reference count per pair lets temporary allowances
(attach, :meth:`CollisionChecker.allowed`) nest with the permanent ones.
"""

from __future__ import annotations

from collections.abc import Iterable

from tasp_cli.world._pb import p

ROBOT, HELD, WORLD = 1, 2, 4
ALL = ROBOT | HELD | WORLD

#: (group, mask) per role.
ROLE_ROBOT = (ROBOT, ALL)
ROLE_HELD = (HELD, ALL)
ROLE_WORLD = (WORLD, ROBOT | HELD)
ROLE_NONE = (0, 0)

LinkKey = tuple[int, int]          # (body, link)
PairKey = tuple[int, int, int, int]


def set_role(cid: int, body: int, n_links: int, role: tuple[int, int]) -> None:
    """Set the group and mask of a body's base (-1) and links 0..n_links-2."""
    for link in range(-1, n_links - 1):
        p.setCollisionFilterGroupMask(body, link, role[0], role[1], physicsClientId=cid)


def _key(a: LinkKey, b: LinkKey) -> PairKey:
    return (*a, *b) if a <= b else (*b, *a)


class PairFilter:
    """Reference-counted ``setCollisionFilterPair`` switches of one client."""

    def __init__(self, cid: int) -> None:
        self.cid = cid
        self._count: dict[PairKey, int] = {}

    def allow(self, pairs: Iterable[tuple[LinkKey, LinkKey]]) -> list[PairKey]:
        """Allow contact for each pair; returns the keys to pass to :meth:`release`."""
        keys = []
        for a, b in pairs:
            if a == b:
                continue
            k = _key(a, b)
            n = self._count.get(k, 0)
            if n == 0:
                p.setCollisionFilterPair(k[0], k[2], k[1], k[3], 0, physicsClientId=self.cid)
            self._count[k] = n + 1
            keys.append(k)
        return keys

    def release(self, keys: Iterable[PairKey]) -> None:
        for k in keys:
            n = self._count.get(k, 0)
            if n <= 1:
                self._count.pop(k, None)
                p.setCollisionFilterPair(k[0], k[2], k[1], k[3], 1, physicsClientId=self.cid)
            else:
                self._count[k] = n - 1

    def allowed(self, a: LinkKey, b: LinkKey) -> bool:
        return self._count.get(_key(a, b), 0) > 0
