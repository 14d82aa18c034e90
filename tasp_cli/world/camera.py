"""Cameras that frame what a step is about, and pictures with a segmentation mask.

Why a framing camera: a fixed bearing on a cluttered scene shows a wall or a door half
the time. A keyframe should show the acting robot and the objects its skill touches, so
the camera looks at their joint bounding box from far enough to fit it, and from a
bearing with a clear line of sight: candidate positions are ray-tested from the camera
to the points that matter (``rayTestBatch``), a ray that first hits something else is
blocked, and a camera whose way to the target crosses a wall is pulled in front of it.

Works on any PyBullet client (the planning world's or the physics world's): callers pass
the client and the bodies that may be seen through (the robot, the focus objects).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from tasp_cli.world._pb import p

#: Bearings tried (degrees, relative to the side of the robot facing its work) and
#: elevations (degrees above the horizon), in order of preference: a three-quarter view
#: from above shows an arm and what it reaches; straight overhead is the last resort.
BEARINGS = (110.0, -110.0, 70.0, -70.0, 150.0, -150.0, 30.0, -30.0, 180.0, 0.0)
ELEVATIONS = (35.0, 50.0, 65.0, 80.0)
#: Closest a pulled-in camera may come to the focus centre, as a share of the fit distance.
MIN_SHARE = 0.35


@dataclass(frozen=True)
class View:
    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    fov: float = 50.0                  # vertical, degrees
    clear: int = 0                     # sight lines that reached their point
    lines: int = 0                     # sight lines tested
    share: float = 1.0                 # of the fit distance (< 1: pulled in front of a wall)


def body_box(cid: int, body: int, links: Sequence[int] | None = None
             ) -> tuple[np.ndarray, np.ndarray]:
    """World AABB of a body over ``links`` (default: its base and every link)."""
    if links is None:
        links = range(-1, p.getNumJoints(body, physicsClientId=cid))
    boxes = [p.getAABB(body, k, physicsClientId=cid) for k in links]
    return (np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0))


def frame(cid: int, boxes: Sequence[tuple[np.ndarray, np.ndarray]],
          points: Iterable[Sequence[float]], see_through: set[int], *, aspect: float,
          facing: float | None = None, fov: float = 50.0, margin: float = 1.15) -> View:
    """A view of ``boxes`` (the first is the robot's) and ``points`` (targets).

    ``facing``: the bearing (rad, world frame) from the robot to its work, if known;
    candidate bearings are taken relative to it so that the arm is seen from the side.
    """
    pts = [np.asarray(x, dtype=float) for x in points]
    lo = np.min([b[0] for b in boxes] + [x for x in pts], axis=0)
    hi = np.max([b[1] for b in boxes] + [x for x in pts], axis=0)
    centre = (lo + hi) / 2.0
    radius = max(float(np.linalg.norm(hi - lo)) / 2.0, 0.3)
    half = math.radians(fov) / 2.0
    half = min(half, math.atan(math.tan(half) * aspect))     # the narrower of the two
    dist = radius / math.sin(half) * margin
    # sight lines: the focus centre, each box's centre and the robot box's corners
    # (drawn 20 % in, where its links are), each target
    rlo, rhi = boxes[0]
    corners = [rlo + (rhi - rlo) * np.array([a, b, c]) for a in (0.2, 0.8)
               for b in (0.2, 0.8) for c in (0.2, 0.8)]
    sights = [centre, *[(b[0] + b[1]) / 2.0 for b in boxes], *corners, *pts]
    base = facing if facing is not None else 0.0
    best: View | None = None
    for elev in ELEVATIONS:
        for bearing in BEARINGS:
            view = _candidate(cid, centre, dist, base + math.radians(bearing),
                              math.radians(elev), sights, see_through, fov)
            if view.clear == view.lines and view.share == 1.0:
                return view
            if best is None or (view.clear, view.share) > (best.clear, best.share):
                best = view
    assert best is not None
    return best


def _candidate(cid: int, centre: np.ndarray, dist: float, azimuth: float, elev: float,
               sights: list[np.ndarray], see_through: set[int], fov: float) -> View:
    direction = np.array([math.cos(elev) * math.cos(azimuth),
                          math.cos(elev) * math.sin(azimuth), math.sin(elev)])
    eye = centre + dist * direction
    # the way out from the focus to the camera: a wall on it would hide everything
    hit = p.rayTestBatch([centre.tolist()], [eye.tolist()], physicsClientId=cid)[0]
    share = 1.0
    if hit[0] >= 0 and hit[0] not in see_through:
        share = max(hit[2] - 0.15 / dist, MIN_SHARE)
        eye = centre + share * dist * direction
    hits = p.rayTestBatch([eye.tolist()] * len(sights), [s.tolist() for s in sights],
                          physicsClientId=cid)
    clear = sum(1 for h in hits if h[0] < 0 or h[0] in see_through or h[2] > 0.97)
    return View(tuple(eye.tolist()), tuple(centre.tolist()), fov, clear,  # type: ignore[arg-type]
                len(sights), round(share, 3))


def render_view(cid: int, view: View, width: int, height: int
                ) -> tuple[np.ndarray, np.ndarray]:
    """(RGB (h, w, 3) uint8, segmentation (h, w) int32: the body id of each pixel, -1
    for none) with PyBullet's TinyRenderer (CPU, no display)."""
    vm = p.computeViewMatrix(view.eye, view.target, (0.0, 0.0, 1.0), physicsClientId=cid)
    pm = p.computeProjectionMatrixFOV(view.fov, width / height, 0.05, 100.0,
                                      physicsClientId=cid)
    _, _, rgba, _, seg = p.getCameraImage(width, height, vm, pm, renderer=p.ER_TINY_RENDERER,
                                          physicsClientId=cid)
    img = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()
    mask = np.asarray(seg, dtype=np.int32).reshape(height, width)
    return img, mask


#: A named object larger than this (m, box diagonal) is context, not focus (a floor, a
#: room-sized region): framing it would shrink the robot to a speck.
MAX_FOCUS = 4.0
#: Targets farther than this from the robot (m) are left out of the frame (the end of a
#: long walk): the robot is what a keyframe must show.
REACH = 3.0


def frame_work(cid: int, robot: int, rbox: tuple[np.ndarray, np.ndarray],
               named: Sequence[int], targets: Iterable[Sequence[float]],
               see_through: set[int], *, aspect: float) -> View:
    """Frame the robot (body ``robot``, world box ``rbox``), the bodies a step names and
    its targets, seen from the side of the robot's work."""
    rc = (rbox[0] + rbox[1]) / 2.0
    boxes = [rbox]
    for body in named:
        box = body_box(cid, body)
        if float(np.linalg.norm(box[1] - box[0])) <= MAX_FOCUS:
            boxes.append(box)
    pts = [np.asarray(t, dtype=float) for t in targets]
    pts = [t for t in pts if float(np.linalg.norm(t - rc)) <= REACH]
    work = [(b[0] + b[1]) / 2.0 for b in boxes[1:]] + pts
    facing = None
    if work:
        d = np.mean(work, axis=0) - rc
        if float(np.hypot(d[0], d[1])) > 0.2:
            facing = math.atan2(float(d[1]), float(d[0]))
    return frame(cid, boxes, pts, {robot, *named, *see_through}, aspect=aspect,
                 facing=facing)
