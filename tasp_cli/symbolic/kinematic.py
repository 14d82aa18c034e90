"""The kinematic symbols refinement asks the compiler for: what each hand holds
(``attached``), where a movable object rests (``rests_on``) and, when the manifest names
them, grasp families (``held_with`` and a hidden ``?grasp``). They make choices the task
level could not see into atoms a learned fact can name (docs/task-level.md, entity
abstraction); ``_Builder`` in compile.py mixes them in.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from tasp_cli.manifest.common import is_param, param_name
from tasp_cli.manifest.literals import Lit
from tasp_cli.manifest.model import AttachChange, DetachChange, Skill
from tasp_cli.symbolic import abstraction
from tasp_cli.symbolic.ir import ROOT


def lca(types: Mapping[str, str | None], names: Iterable[str]) -> str:
    """The most specific common ancestor of ``names`` (the root if they share none)."""
    def chain(t: str) -> list[str]:
        out = [t]
        while t != ROOT:
            t = types.get(t) or ROOT
            out.append(t)
        return out

    chains = [chain(t) for t in sorted(set(names))]
    if not chains:
        return ROOT
    common = [t for t in chains[0] if all(t in c for c in chains[1:])]
    return common[0] if common else ROOT


def ref_type(skill: Skill, ref: str, objects: Mapping[str, str]) -> str:
    if is_param(ref):
        return skill.params.get(param_name(ref), ROOT)
    return objects.get(ref, ROOT)



class KinematicSymbols:
    """Mixin of ``compile._Builder``: the shared tables (``lp``, ``types``, ``objects``,
    ``predicates``, ``namer``, ``init``) and ``_is``, ``_attach_types``, ``_takeable``
    come from the builder."""

    lp: Any
    types: dict[str, str | None]
    objects: dict[str, str]
    predicates: dict[str, tuple[str, ...]]
    namer: Any
    init: set[Any]
    attached: str | None
    hands: list[str]
    rests: str | None
    supports_of: list[str]
    held_with: str | None
    family_type: str
    families: dict[str, dict[str, str]]
    family_pre: dict[str, str]
    grasp_poses: dict[tuple[str, str], tuple[int, ...]]

    def _is(self, t: str, sup: str) -> bool:
        raise NotImplementedError

    def _attach_types(self) -> list[str]:
        raise NotImplementedError

    def _takeable(self, attach_types: list[str]) -> list[str]:
        raise NotImplementedError

    def _kinematic_effects(self, skill: Skill, ch: AttachChange | DetachChange) -> list[Lit]:
        """What an attach or detach does to ``attached`` and ``rests_on``. A detach does
        not say which group let go, and an attach not where the object stood, so both
        delete the atom for every group / surface: deleting a false atom is a no-op, and
        no hidden parameter multiplies the groundings."""
        out: list[Lit] = []
        if isinstance(ch, AttachChange):
            obj = ch.attach
            if self.attached:
                group = self._group_ref(skill, ch)
                args = (obj, group) if self.hands and group else (obj,)
                out.append(Lit(predicate=self.attached, args=args))
            if self.rests:
                out += [Lit(predicate=self.rests, args=(obj, s), negated=True)
                        for s in self.supports_of]
            return out
        obj = ch.detach
        if self.attached:
            out += ([Lit(predicate=self.attached, args=(obj, g), negated=True)
                     for g in self.hands] if self.hands else
                    [Lit(predicate=self.attached, args=(obj,), negated=True)])
        if self.rests and ch.onto:
            out.append(Lit(predicate=self.rests, args=(obj, ch.onto)))
        return out

    def _group_ref(self, skill: Skill, ch: AttachChange) -> str | None:
        """The attach's group when the task level can name it (a parameter typed as a
        task-level group, or a group that is a task object), else None."""
        ref = ch.group
        if ref is None:
            return None
        if is_param(ref):
            return ref if param_name(ref) in skill.params else None
        return ref if ref in self.objects else None

    def grasp_families(self) -> str | None:
        """Grasp families as task-level symbols, for every attach skill whose grasp poses
        name a ``family`` (poses without one get ``grasp<i>``): a symbol per family name,
        a hidden ``?grasp`` on the skill limited to its families by a static predicate,
        and ``held_with(?o, ?family)`` from the attach until the detach."""
        m = self.lp.manifest.model
        named = {s: sk for s, sk in m.skills.items() if sk.grasps is not None and
                 any(gp.family for gp in sk.grasps.poses) and
                 any(isinstance(ch, AttachChange)
                     for ch in (sk.envelope.changes if sk.envelope else []))}
        if not named:
            return None
        self.family_type = self.namer.fresh("grasp_family")
        self.types[self.family_type] = None
        symbols: dict[str, str] = {}
        for sname, skill in sorted(named.items()):
            assert skill.grasps is not None
            fams: dict[str, list[int]] = {}
            for i, gp in enumerate(skill.grasps.poses):
                fams.setdefault(gp.family or f"grasp{i + 1}", []).append(i)
            self.families[sname] = {}
            for fam, idx in fams.items():
                if fam not in symbols:
                    symbols[fam] = self.namer.fresh(fam)
                    self.objects[symbols[fam]] = self.family_type
                sym = symbols[fam]
                self.families[sname][fam] = sym
                self.grasp_poses[(sname, sym)] = tuple(idx)
            self.family_pre[sname] = self.namer.fresh(f"family_of_{sname.lower()}")
            self.predicates[self.family_pre[sname]] = (self.family_type,)
            self.init |= {(self.family_pre[sname], sym) for sym in self.families[sname].values()}
        self.held_with = self.namer.fresh("held_with")
        self.predicates[self.held_with] = (lca(self.types, self._attach_types()),
                                           self.family_type)
        return self.held_with

    def attachments(self) -> str | None:
        """The ``attached`` predicate: binary over the task-level groups (the bimanual
        hands) when some attach names one, else unary (the one arm holds ``o``)."""
        m, p = self.lp.manifest.model, self.lp.model
        attach_types = self._attach_types()
        if not attach_types:
            return None
        named = [(skill, ch) for skill in m.skills.values()
                 for ch in (skill.envelope.changes if skill.envelope else [])
                 if isinstance(ch, AttachChange) and self._group_ref(skill, ch)]
        self.attached = self.namer.fresh("attached")
        obj_type = lca(self.types, attach_types)
        if named:
            types = [ref_type(skill, ch.group or "", self.objects) for skill, ch in named]
            group_type = lca(self.types, types)
            self.hands = sorted(o for o, t in self.objects.items()
                                if self._is(t, group_type) and o in m.robot.groups)
            self.predicates[self.attached] = (obj_type, group_type)
        else:
            self.predicates[self.attached] = (obj_type,)
        for o, held in sorted(p.robot.holding.items()):
            if o in self.objects and (not self.hands or held.group in self.hands):
                self.init.add((self.attached, o, held.group) if self.hands
                              else (self.attached, o))
        return self.attached

    def supports(self) -> str | None:
        """The ``rests_on`` predicate over the surfaces some detach puts objects onto,
        true at the start where the geometry says so (``abstraction.rests_on``)."""
        m, p = self.lp.manifest.model, self.lp.model
        onto_types = [ref_type(skill, ch.onto, self.objects)
                      for skill in m.skills.values()
                      for ch in (skill.envelope.changes if skill.envelope else [])
                      if isinstance(ch, DetachChange) and ch.onto]
        attach_types = self._attach_types()
        if not onto_types or not attach_types:
            return None
        self.supports_of = sorted(o for o, obj in p.objects.items()
                                  if obj.surface is not None and o in self.objects and
                                  any(self._is(self.objects[o], t) for t in onto_types))
        if not self.supports_of:
            return None
        self.rests = self.namer.fresh("rests_on")
        self.predicates[self.rests] = (lca(self.types, attach_types),
                                       lca(self.types, onto_types))
        poses = abstraction.world_poses(p)
        for o in self._takeable(attach_types):
            for s in self.supports_of:
                if abstraction.rests_on(p, poses, o, s):
                    self.init.add((self.rests, o, s))
        return self.rests

