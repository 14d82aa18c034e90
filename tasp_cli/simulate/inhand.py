"""The estimate of how each held object sits in its hand, fused over the looks at it.

Why fuse: a grasp is rigid while it lasts, but every look at a held object is off by
the perception's noise, in the world plane of the moment the look was taken. A tool
seen while hanging vertically (a knife after a scoop) is off along what becomes its
normal when the next skill lays it flat, so one look can put a blade a centimetre above
the bread it is meant to touch. Averaging the looks since the grasp began shrinks that
error with their number; a look far from the estimate means the object moved in the
hand (slipped, was pushed), and the estimate starts again from it.

The runner, not the executor, fuses: an Executor reports what it perceives, once, as a
real robot's perception would, and every executor gets the same estimate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tasp_cli.simulate.observation import Observation
from tasp_cli.world.transforms import PoseT, angle_between, slerp

#: A look this far (m, rad) from the fused estimate means the object moved in the hand.
SLIPPED = (0.03, 0.3)
#: Extra looks at a held tool before a step whose target is the tool's own frame: the
#: skill's contact with its surface depends on where the tool is in the hand.
TOOL_LOOKS = 4


@dataclass
class _Estimate:
    group: str
    pos: np.ndarray
    quat: np.ndarray
    looks: int = 1


class HeldEstimates:
    """Per held object, the mean of the looks at its in-hand pose since it was grasped."""

    def __init__(self) -> None:
        self._est: dict[str, _Estimate] = {}

    def fuse(self, obs: Observation) -> Observation:
        """``obs`` with each held object's in-hand pose replaced by the fused estimate
        (in place, and returned): an object not held in ``obs`` is forgotten."""
        for name in [n for n in self._est if n not in obs.held]:
            del self._est[name]
        for name, (group, local) in obs.held.items():
            est = self._est.get(name)
            if est is None or est.group != group or _far(est, local):
                self._est[name] = _Estimate(group, np.array(local[0], dtype=float),
                                            np.array(local[1], dtype=float))
                continue
            est.looks += 1
            w = 1.0 / est.looks
            est.pos = est.pos + w * (np.asarray(local[0], dtype=float) - est.pos)
            quat = slerp(est.quat, local[1], w)
            est.quat = quat / np.linalg.norm(quat)
            obs.held[name] = (group, (est.pos.copy(), est.quat.copy()))
        return obs

    def looks(self, name: str) -> int:
        """How many looks the estimate of ``name`` averages (0: not held)."""
        est = self._est.get(name)
        return 0 if est is None else est.looks


def _far(est: _Estimate, local: PoseT) -> bool:
    return (float(np.linalg.norm(np.asarray(local[0]) - est.pos)) > SLIPPED[0]
            or angle_between(local[1], est.quat) > SLIPPED[1])
