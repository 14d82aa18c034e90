"""packed_pr2like (issue 17): PDDLStream's packed problem posed for tasp. The generator
lays the blocks out by the peer's rule from a seed, the shipped file is its seed-0
instance, and a small instance plans end to end (real Fast Downward, OMPL, PyBullet)
with a walk before every Pick and every Place to a base pose the step sampled."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from bench_helpers import ROOT, family, load, plan

from tasp_cli.manifest.load import load_problem

SHIPPED = ROOT / "problems" / "bench" / "packed_pr2like.yaml"


def gen():  # type: ignore[no-untyped-def]
    return family("packed")


@pytest.mark.parametrize("seed", [0, 1, 7])
@pytest.mark.parametrize("size", [1, 5, 12])
def test_layout_follows_the_peers_rule(size: int, seed: int) -> None:
    g = gen()
    blocks = g.random_layout(size, seed)
    assert len(blocks) == size
    plate = g._rect(0.0, 0.0, 0.0, 0.27, 0.27)
    bodies = [g._rect(x, y, yaw, 0.07, 0.07) for x, y, yaw in blocks]
    for (_, _, yaw), body in zip(blocks, bodies, strict=True):
        assert -math.pi <= yaw <= math.pi
        assert all(abs(px) <= 0.3 + 1e-4 and abs(py) <= 0.6 + 1e-4 for px, py in body)
        assert g.rect_distance(body, plate) >= 0.05
    for i, a in enumerate(bodies):
        for b in bodies[i + 1:]:
            assert g.rect_distance(a, b) >= 0.05
    assert g.random_layout(size, seed) == blocks          # deterministic in the seed


def test_rect_distance_is_exact() -> None:
    g = gen()
    a = g._rect(0.0, 0.0, 0.0, 0.1, 0.1)
    assert g.rect_distance(a, g._rect(0.3, 0.0, 0.0, 0.1, 0.1)) == pytest.approx(0.2)
    # a diamond whose corner points at the square's side
    d = g._rect(0.2, 0.0, math.pi / 4, 0.1, 0.1)
    assert g.rect_distance(a, d) == pytest.approx(0.15 - 0.05 * math.sqrt(2))
    assert g.rect_distance(a, g._rect(0.05, 0.05, 0.3, 0.1, 0.1)) == 0.0


def test_the_shipped_problem_is_the_seed_0_instance(tmp_path: Path) -> None:
    """Byte for byte but the manifest and schema paths (relative to where it is written)."""
    path = gen().write_pr2like(5, tmp_path, 0)

    def body(p: Path) -> list[str]:
        return [ln for ln in p.read_text().splitlines()
                if not ln.startswith(("manifest:", "# yaml-language-server"))]
    assert body(path) == body(SHIPPED)
    lp = load_problem(SHIPPED)
    assert sorted(o for o, obj in lp.model.objects.items() if obj.movable) == \
        [f"b{i}" for i in range(1, 6)]
    assert all(p.base is None for n, p in lp.model.places.items() if n != "p_start")


def test_a_crowded_table_is_refused_with_the_reason() -> None:
    with pytest.raises(ValueError, match="no room for block"):
        gen().random_layout(40, 0)


@pytest.mark.slow
def test_two_blocks_plan_with_a_walk_before_every_step(tmp_path: Path) -> None:
    lp = load("pr2like", 2, tmp_path / "inst")
    out = plan(lp, seed=0)
    assert out.status == "solved", out.failure
    assert [s.skill for s in out.plan] == ["GoTo", "Pick", "GoTo", "Place"] * 2
    for step, ref in zip(out.plan, out.refinements, strict=True):
        if step.skill == "GoTo":     # stood in the next step's annulus round its object
            obj = step.args[0].removeprefix("at_")
            ox, oy = lp.model.objects[obj].pose.xyz[:2]
            bx, by = ref.targets[0].world_xyz[:2]
            assert 0.6 - 1e-6 <= math.hypot(bx - ox, by - oy) <= 0.94 + 1e-6
