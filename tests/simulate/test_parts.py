"""The simulation's parts on their own: coverage marking, the trust rule, trajectory
waypoints, which objects a perturbation moves, skill outcomes and classifiers."""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from sim_helpers import PROBLEMS

from tasp_cli.errors import InputError
from tasp_cli.manifest.common import BoxShape
from tasp_cli.simulate.coverage import Coverage
from tasp_cli.simulate.executor import as_outcome
from tasp_cli.simulate.observation import perturbed_objects
from tasp_cli.skills import classifiers, registry
from tasp_cli.skills.protocol import SkillOutcome, Status
from tasp_cli.skills.trajectory_playback import waypoints
from tasp_cli.world.transforms import as_pose, rpy_to_quat


@dataclass
class Spec:
    """A stand-in for a problem object: just its shapes."""

    shape: Any = None
    shapes: Any = None
    models: Any = None


BOARD = Spec(BoxShape(box=(0.02, 0.8, 0.6), xyz=(-0.01, 0.0, 0.0)))
ERASER = Spec(BoxShape(box=(0.12, 0.05, 0.04)))
#: the eraser with its felt (its -z face) flat on the board's +x face, long side vertical
ON_BOARD = as_pose((0.02, 0.1, 0.0), rpy_to_quat((0.0, -np.pi / 2, 0.0)))


def test_coverage_marks_the_footprint_of_a_tool_touching_the_face() -> None:
    cov = Coverage()
    board = as_pose((0.0, 0.0, 0.0))
    frac = cov.mark("b1", BOARD, board, ERASER, ON_BOARD)
    grid = cov.grids["b1"]
    assert grid.axis == 0 and grid.sign == 1.0 and grid.covered.shape == (40, 30)
    assert frac == pytest.approx((2 * 6) / (40 * 30))   # cell centres under 5 x 12 cm
    lifted = (ON_BOARD[0] + np.array([0.01, 0.0, 0.0]), ON_BOARD[1])
    assert cov.mark("b1", BOARD, board, ERASER, (lifted[0] + [0, -0.3, 0], lifted[1])) == frac


def test_trust_rule_names_the_code_it_refuses(monkeypatch: pytest.MonkeyPatch) -> None:
    assert registry.origin("tasp_cli.skills.force_control:wipe", {}) == "tasp"
    assert registry.origin("tasp_cli.skills.force_control:_Wiper", {}) is None
    assert registry.origin("acme.skills:wipe", {"acme.skills:wipe": "acme"}) == "plugin acme"
    monkeypatch.setattr(registry, "plugins", lambda: {"acme.skills:wipe": "acme"})
    refs = [registry.CodeRef("acme.skills:wipe", "a"), registry.CodeRef("evil:run", "b")]
    with pytest.raises(InputError) as err:
        registry.check_trust(refs, trust=False)
    assert "evil:run" in str(err.value) and "acme" not in str(err.value)
    assert registry.check_trust(refs, trust=True) == refs[1:]
    with pytest.raises(InputError, match="cannot import 'no_such_module_xyz'"):
        registry.load("no_such_module_xyz:run")
    with pytest.raises(InputError, match="has no attribute"):
        registry.load("tasp_cli.skills.classifiers:nothing_here")


def test_playback_waypoints_start_where_the_skill_starts() -> None:
    path = np.array([[0.0, -0.04, 0.01], [0.0, 0.0, 0.005], [0.0, 0.04, 0.01]])
    pts = waypoints(path, 0.0)
    assert np.allclose(pts[0][0], 0.0) and np.allclose(pts[-1][0], [0.0, 0.08, 0.0])
    assert max(np.linalg.norm(b[0] - a[0]) for a, b in itertools.pairwise(pts)) <= 0.0101
    twisted = waypoints(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -0.08]]), np.pi)
    angles = [a for _, a in twisted]
    assert max(angles) == pytest.approx(np.pi) and angles[-1] == pytest.approx(0.0)


def test_perturbation_moves_movable_objects_and_free_standing_supports() -> None:
    from tasp_cli.manifest.load import load_problem

    spot = load_problem(PROBLEMS / "spot_erase_board.yaml")
    assert perturbed_objects(spot) == ["c1", "f1", "e1"]     # e1 rides in c1: after it
    bimanual = load_problem(PROBLEMS / "bimanual_peanut_butter.yaml")
    assert perturbed_objects(bimanual) == ["table", "j0", "k0", "b0"]


def test_skill_results_become_outcomes() -> None:
    @dataclass
    class PolicyResult:                       # a plugin's own result type
        status: str
        message: str
        info: dict[str, Any]

        @property
        def success(self) -> bool:
            return self.status == "succeeded"

    out = as_outcome(PolicyResult("succeeded", "closed", {"steps": 9, "tip": [1, 2]}))
    assert out.ok and out.data == {"steps": 9}
    assert as_outcome(False).status is Status.EXECUTION_FAILURE
    assert as_outcome(SkillOutcome.failure("no")).message == "no"
    assert not as_outcome(object()).ok


class View:
    predicate = "smudged"   # the classifiers look their threshold up by the view's name

    def __init__(self, coverage: float, threshold: float | None) -> None:
        self._c, self._t = coverage, threshold

    def coverage(self, surface: str) -> float:
        return self._c

    def param(self, predicate: str, name: str, default: Any) -> Any:
        assert predicate == self.predicate
        return default if self._t is None else self._t


def test_classifiers_read_coverage_against_the_skills_threshold() -> None:
    assert classifiers.board_dirty(View(0.89, 0.9), "b1")
    assert not classifiers.board_dirty(View(0.9, 0.9), "b1")
    assert classifiers.bread_covered(View(0.6, None), "b0")
    assert not classifiers.bread_covered(View(0.4, None), "b0")
