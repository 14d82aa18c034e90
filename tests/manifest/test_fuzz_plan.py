"""Property: a mutated *problem* given to `tasp plan` ends with a documented exit code
(0 ok, 2 invalid input, 3 no task plan, 4 no refinement, 5 time limit), never 1.

The mutations are test_fuzz.py's (delete keys, swap values for hostile ones, rename
references, copy subtrees, damage the text), applied to problems that plan in a few
seconds; each mutant is written into a scratch copy of the repository layout (so its
relative paths resolve) and planned through the CLI with small count budgets, so
every example is bounded by counts, not by time. The default suite runs a few
examples; the slow step runs 300 (derandomized: the same cases every time).
"""

from __future__ import annotations

import copy
import functools
import json
import tempfile
from collections import Counter
from pathlib import Path

import pytest
import test_fuzz as fuzz  # type: ignore[import-not-found]
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tasp_cli.cli import _run
from tasp_cli.manifest.yamlio import loads
from tasp_cli.refine import settings as refine_settings

REPO = fuzz.REPO
PROBLEMS = [REPO / "problems" / "bench" / "kuka_cook.yaml",
            REPO / "tests" / "manifest" / "fixtures" / "mini_problem.yaml",
            REPO / "problems" / "spot_erase_board.yaml",
            REPO / "problems" / "bimanual_peanut_butter.yaml"]
WEIGHTS = [0, 0, 0, 1, 1, 2, 3]          # indices into PROBLEMS: the quick ones more often
for _p in PROBLEMS:                     # the mutation strategies read these tables
    fuzz.TEXTS.setdefault(_p, _p.read_text())
    fuzz.DATA.setdefault(_p, loads(fuzz.TEXTS[_p], _p).data)

SMALL = functools.partial(refine_settings.RefineSettings, max_task_plans=3,
                          samples_per_step=2, ik_restarts=6, max_step_attempts=12,
                          motion_iterations=400)
DOCUMENTED = {0, 2, 3, 4, 5}
SEEN: Counter[int] = Counter()


@st.composite
def moved_numbers(draw: st.DrawFn, source: Path) -> str:
    """Numbers scaled, negated, zeroed or shifted: mostly still valid problems, so the
    planner itself (task search, refinement, blame) meets odd geometry."""
    data = copy.deepcopy(fuzz.DATA[source])
    paths = [p for p in fuzz._paths(data)
             if isinstance(v := fuzz._get(data, p), (int, float)) and not isinstance(v, bool)]
    for _ in range(draw(st.integers(1, 4))):
        path = draw(st.sampled_from(paths))
        old = fuzz._get(data, path)
        how = draw(st.sampled_from(["scale", "shift", "negate", "zero"]))
        new = {"scale": old * draw(st.sampled_from([0.5, 1.5, 3.0, 10.0])),
               "shift": old + draw(st.floats(-1.0, 1.0, allow_nan=False)),
               "negate": -old, "zero": 0}[how]
        data = fuzz._set(data, path, type(old)(new) if isinstance(old, int) else new)
    return json.dumps(data, indent=1)


@st.composite
def problem_cases(draw: st.DrawFn) -> tuple[Path, str]:
    source = PROBLEMS[draw(st.sampled_from(WEIGHTS))]
    kind = draw(st.sampled_from(["numbers", "numbers", "data", "text"]))
    mutate = {"numbers": moved_numbers(source), "data": fuzz.mutated_data(source),
              "text": fuzz.mutated_text(source)}[kind]
    return source, draw(mutate)


def _scratch_layout(tmp: Path) -> None:
    """The repository's folders a problem names, linked into ``tmp``."""
    for name in ("manifests", "robots"):
        (tmp / name).symlink_to(REPO / name)
    fixtures = tmp / "tests" / "manifest" / "fixtures"
    fixtures.mkdir(parents=True)
    for f in (REPO / "tests" / "manifest" / "fixtures").iterdir():
        (fixtures / f.name).symlink_to(f)
    (tmp / "problems" / "bench").mkdir(parents=True)


def plan_exit_code(source: Path, text: str) -> int:
    with tempfile.TemporaryDirectory(prefix="tasp-fuzz-plan-") as tmp_s, \
            pytest.MonkeyPatch.context() as mp:
        tmp = Path(tmp_s)
        _scratch_layout(tmp)
        path = tmp / source.relative_to(REPO).parent / f"fuzz_{source.name}"
        path.write_text(text)
        mp.setattr(refine_settings, "RefineSettings", SMALL)
        code = _run(["plan", str(path), "-o", str(tmp / "out"), "--time-limit", "60"])
    SEEN[code] += 1
    return code


def _check(case: tuple[Path, str]) -> None:
    code = plan_exit_code(*case)
    assert code in DOCUMENTED, f"exit {code} (1 is an internal error) for a mutant of " \
        f"{case[0].name}:\n{case[1][:2000]}"


_SETTINGS = {"deadline": None, "derandomize": True, "database": None,
             "suppress_health_check": [HealthCheck.too_slow, HealthCheck.data_too_large]}


@settings(max_examples=6, **_SETTINGS)
@given(problem_cases())
def test_mutated_problems_plan_to_a_documented_exit_code(case: tuple[Path, str]) -> None:
    _check(case)


@pytest.mark.slow
@settings(max_examples=300, **_SETTINGS)
@given(problem_cases())
def test_many_mutated_problems_plan_to_a_documented_exit_code(case: tuple[Path, str]) -> None:
    _check(case)


@pytest.fixture(autouse=True, scope="module")
def _report_exit_codes() -> object:
    """The exit codes met, printed at the end (pytest -s shows them)."""
    yield None
    print(f"\ntasp plan over mutated problems: exit codes {dict(sorted(SEEN.items()))}")
