"""Which code a bundle may run, and loading it by ``module:callable``.

Why a trust rule: bundles travel (copied to a robot's computer, attached to a CI
artifact), and a bundle names code to run (``implementation.sim``, classifier entry
points). Importing a module runs it, so ``tasp simulate`` imports only:

- tasp's own implementations, listed here by name (not "anything under tasp_cli"),
- plugins installed in the environment under the entry-point group ``tasp.skills``
  (a package declares ``[project.entry-points."tasp.skills"] wipe = "pkg.mod:wipe"``;
  a bundle naming ``pkg.mod:wipe`` then runs it), and
- anything else only when the user passes ``--trust``.

A refusal names every ``module:callable`` it would have run, so the user can judge.
Loading is lazy and loud: an entry point that fails to import says why.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from tasp_cli.errors import Diagnostic, InputError, Location

ENTRY_POINT_GROUP = "tasp.skills"

#: tasp's own simulated implementations and classifiers.
BUILTIN: frozenset[str] = frozenset({
    "tasp_cli.skills.motion_planned:navigate",
    "tasp_cli.skills.motion_planned:pick",
    "tasp_cli.skills.motion_planned:place",
    "tasp_cli.skills.trajectory_playback:follow",
    "tasp_cli.skills.force_control:wipe",
    "tasp_cli.skills.builtin:open_door",
    "tasp_cli.skills.builtin:treat",
    "tasp_cli.skills.learned_policy:close_door",
    "tasp_cli.skills.classifiers:board_dirty",
    "tasp_cli.skills.classifiers:bread_covered",
    "tasp_cli.skills.classifiers:treated_clean",
    "tasp_cli.skills.classifiers:treated_cook",
})


@dataclass(frozen=True)
class CodeRef:
    """One ``module:callable`` a bundle names, and where (for messages)."""

    target: str
    where: str


def plugins() -> dict[str, str]:
    """Installed ``tasp.skills`` entry points: ``module:callable`` -> distribution."""
    from importlib.metadata import entry_points

    out: dict[str, str] = {}
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        dist = getattr(getattr(ep, "dist", None), "name", None) or "?"
        out[ep.value.replace(" ", "")] = dist
    return out


def origin(target: str, installed: dict[str, str] | None = None) -> str | None:
    """'tasp', 'plugin <dist>', or None when the target needs --trust."""
    if target in BUILTIN:
        return "tasp"
    installed = plugins() if installed is None else installed
    if target in installed:
        return f"plugin {installed[target]}"
    return None


def check_trust(refs: Iterable[CodeRef], *, trust: bool) -> list[CodeRef]:
    """The refs that need --trust; raise InputError (exit 2) if any and not ``trust``."""
    installed = plugins()
    untrusted = [r for r in refs if origin(r.target, installed) is None]
    if untrusted and not trust:
        raise InputError([
            Diagnostic(Location(r.where), "untrusted-code",
                       f"the bundle would run '{r.target}', which is neither tasp's own nor "
                       f"an installed '{ENTRY_POINT_GROUP}' plugin: refusing to import it "
                       "(re-run with --trust if you trust this bundle's code)")
            for r in untrusted])
    return untrusted


def load(target: str, where: str = "<bundle>") -> Callable[..., Any]:
    """Import ``module:callable`` (after the trust check); failures are exit-2 errors."""
    module, _, attr = target.partition(":")
    if not module or not attr:
        raise InputError([Diagnostic(Location(where), "bad-entry-point",
                                     f"'{target}' is not of the form module:callable")])
    from tasp_cli.skills.boundary import SkillCrash, guarded

    try:  # importing runs the module: SystemExit or an interrupt from it is its failure
        obj: Any = guarded(target, importlib.import_module, module)
    except SkillCrash as crash:  # a plugin that fails to import must say why
        raise InputError([Diagnostic(Location(where), "entry-point-import",
                                     f"cannot import '{module}' for '{target}': "
                                     f"{crash.kind}: {crash.detail}")]) from None
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise InputError([Diagnostic(Location(where), "entry-point-missing",
                                         f"'{module}' has no attribute '{attr}'")])
        obj = getattr(obj, part)
    if not callable(obj):
        raise InputError([Diagnostic(Location(where), "entry-point-missing",
                                     f"'{target}' is not callable")])
    return obj  # type: ignore[no-any-return]
