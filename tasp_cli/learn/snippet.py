"""Write a learned envelope in the manifest language, and merge it into a manifest.

The snippet is an ``envelope:`` block (flow mappings, one target a line, as the
shipped manifests write them) preceded by a comment block with the figures of the
fit. What the fit does not learn (the skill's ``changes``, an initiation
``configuration``) is carried over from the manifest as written. ``merge`` replaces
the skill's ``envelope:`` block in the manifest text and leaves every other line, its
comments included, as it was.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

from tasp_cli.learn.fit import EnvelopeFit
from tasp_cli.learn.learner import Learned, LearnSettings
from tasp_cli.learn.notation import param

#: how a learned block's comment begins (merge recognises an earlier one by it)
LEARNED = "learned by tasp learn-envelope"
_PLAIN = re.compile(r"^[$?]?[A-Za-z_][A-Za-z0-9_.-]*$")


def _num(v: float, nd: int = 4) -> str:
    r = round(float(v), nd)
    return repr(0.0 if r == 0 else r)


def _up(v: float, nd: int = 4) -> str:
    """A tolerance rounded up, so the rounded figure still holds what it should."""
    return repr(math.ceil(float(v) * 10**nd - 1e-9) / 10**nd)


def _vec(v: Any, nd: int = 4) -> str:
    return "[" + ", ".join(_num(x, nd) for x in v) + "]"


def _range(lo: float, hi: float) -> str:
    return f"[{math.floor(lo * 1e4) / 1e4!r}, {math.ceil(hi * 1e4) / 1e4!r}]"


def flow(value: Any) -> str:
    """Plain data (as a YAML file held it) in flow style."""
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {flow(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(flow(v) for v in value) + "]"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    if value is None:
        return "null"
    s = str(value)
    return s if _PLAIN.match(s) and s not in ("true", "false", "null") else json.dumps(s)


def _block(indent: int, head: str, items: list[tuple[str, str]]) -> list[str]:
    """``head:`` then one ``key: value`` line per item (block style, short lines)."""
    pad = " " * indent
    return [f"{pad}{head}", *(f"{pad}  {k}: {v}" for k, v in items)]


def _tol(xyz: float, rpy: float) -> str:
    return f"{{xyz: {_up(xyz)}, rpy: {_up(rpy)}}}"


def _tip_items(f: EnvelopeFit, multi: bool) -> list[tuple[str, str]]:
    t = f.tip
    assert t is not None
    items = [("group", t.effector.group)] if multi else []
    items.append(("relative_to", param(t.reference.param)))
    if t.reference.frame:
        items.append(("frame", t.reference.frame))
    if t.effector.tool:
        items.append(("tool", f"{{object: {param(t.effector.tool[0])}, "
                              f"frame: {t.effector.tool[1]}}}"))
    b = t.ball
    return [*items, ("xyz", _vec(b.xyz)), ("rpy", _vec(b.rpy)), ("tol", _tol(b.tol_xyz,
                                                                           b.tol_rpy))]


def envelope_lines(learned: Learned, kept: dict[str, Any], multi: bool) -> list[str]:
    """The ``envelope:`` block, two-space indented, without its comments."""
    f = learned.fit
    out = ["envelope:"]
    init: list[str] = []
    if f.base is not None:
        b = f.base.box
        init += _block(4, "base:", [("relative_to", param(f.base.param)),
                                    ("x", _range(b.lo[0], b.hi[0])),
                                    ("y", _range(b.lo[1], b.hi[1])),
                                    ("yaw", _range(b.lo[2], b.hi[2]))])
    if f.tip is not None:
        init += _block(4, "tip:", _tip_items(f, multi))
    if "configuration" in kept.get("initiation", {}):
        init.append(f"    configuration: {flow(kept['initiation']['configuration'])}")
    if init:
        out += ["  initiation:", *init]
    if f.termination is not None and f.tip is not None:
        t = f.termination
        group = [("group", f.tip.effector.group)] if multi else []
        via = [("via", "[" + ", ".join(_vec(v) for v in f.via) + "]")] if f.via else []
        out += ["  termination:", *_block(4, "tip:", [
            *group, ("relative_to", "initiation"), ("xyz", _vec(t.xyz)),
            ("rpy", _vec(t.rpy)), ("tol", _tol(t.tol_xyz, t.tol_rpy)), *via])]
    if f.sweep is not None:
        sw = f.sweep
        out.append("  sweep:")
        for ext, centre in sw.boxes:
            out.append(f"    - {{relative_to: {param(sw.param)}, box: {_vec(ext, 3)}, "
                       f"xyz: {_vec(centre, 3)}}}")
    for key, value in kept.items():
        if key not in ("initiation", "termination", "sweep"):
            out.append(f"  {key}: {flow(value)}")
    return out


def _pct(v: float | None) -> str:
    return "n/a" if v is None else f"{100 * v:.1f}%"


def comment_lines(learned: Learned, s: LearnSettings, sources: list[str]) -> list[str]:
    f = learned.fit
    tr, ho = learned.train.to_json(), learned.held_out.to_json()
    n_ok = tr["successes"] + ho["successes"]
    out = [f"{LEARNED} from {learned.demos} demonstrations of "
           f"{learned.skill} ({n_ok} successful) in {', '.join(sources)}",
           f"fit on {tr['successes'] + tr['failures']}, {ho['successes'] + ho['failures']} "
           f"held out; coverage {s.coverage:g} (termination {s.termination_coverage:g})"]
    if f.tip is not None:
        t = f.tip
        out.append(f"initiation tip: {t.effector.label()} in {t.reference.label()}, "
                   f"median residual {100 * t.spread_m:.2f} cm / {t.spread_rad:.3f} rad, "
                   f"tolerance {100 * t.ball.tol_xyz:.2f} cm / {t.ball.tol_rpy:.3f} rad"
                   + (f", {t.shrunk_by} failure(s) shrunk out" if t.shrunk_by else ""))
    if f.base is not None:
        size = f.base.box.hi - f.base.box.lo
        out.append(f"initiation base: in {f.base.param}'s floor frame, {100 * size[0]:.1f} x "
                   f"{100 * size[1]:.1f} cm, yaw {size[2]:.3f} rad"
                   + (f", {f.base.shrunk_by} failure(s) shrunk out" if f.base.shrunk_by else ""))
    out.append(f"training: {_pct(tr['successes_inside'])} of successes inside, "
               f"{_pct(tr['failures_outside'])} of failures outside")
    out.append(f"held out: {_pct(ho['successes_inside'])} of {ho['successes']} successes "
               f"inside, {_pct(ho['failures_outside'])} of {ho['failures']} failures outside")
    if f.termination is not None:
        out.append(f"termination: median residual {100 * f.term_spread[0]:.2f} cm / "
                   f"{f.term_spread[1]:.3f} rad")
    if f.sweep is not None:
        out.append(f"sweep: {len(f.sweep.boxes)} box(es) along the runs "
                   f"({f.sweep.box_volume:.4f} m3, {s.sweep_margin:g} m margin) around "
                   f"{f.sweep.points} swept points; smallest oriented box "
                   f"{f.sweep.obb_volume:.4f} m3, convex hull {f.sweep.hull_volume:.4f} m3")
    out += [f"note: {n}" for n in f.notes]
    return [f"# {line}" for line in out]


def snippet_text(learned: Learned, kept: dict[str, Any], multi: bool, s: LearnSettings,
                 sources: list[str]) -> str:
    return "\n".join([*comment_lines(learned, s, sources),
                      *envelope_lines(learned, kept, multi)]) + "\n"


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip(" "))


def merge(text: str, skill_line: int, envelope_line: int | None, block: str) -> str:
    """The manifest text with the skill's envelope block replaced by ``block`` (or
    added at the end of the skill when it has none). Lines are 1-based."""
    lines = text.splitlines(keepends=True)
    skill_indent = _indent(lines[skill_line - 1])

    def block_end(start: int, indent: int) -> int:
        end = start + 1
        last = start
        while end < len(lines):
            ln = lines[end]
            if ln.strip() and _indent(ln) <= indent:
                break
            if ln.strip() and not ln.lstrip().startswith("#"):
                last = end
            end += 1
        return last + 1

    if envelope_line is not None:
        at = envelope_line - 1
        indent = _indent(lines[at])
        stop = block_end(at, indent)
        # an earlier learned block's comments go with it (merging again replaces them)
        top = at
        while top > 0 and lines[top - 1].lstrip().startswith("#"):
            top -= 1
        if top < at and lines[top].lstrip().startswith(f"# {LEARNED}"):
            at = top
    else:
        children = [i for i in range(skill_line, len(lines)) if lines[i].strip()]
        indent = next((_indent(lines[i]) for i in children
                       if _indent(lines[i]) > skill_indent), skill_indent + 2)
        at = stop = block_end(skill_line - 1, skill_indent)
    pad = " " * indent
    new = [pad + ln + "\n" if ln else "\n" for ln in block.rstrip("\n").split("\n")]
    return "".join(lines[:at] + new + lines[stop:])
