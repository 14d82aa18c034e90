"""Base regions given as an annulus (`radius: [min, max]`, issue 17): validated as one
of the two region forms, sampled uniformly over the annulus's area, and gridded
without repeating the closing angle."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

from tasp_cli.manifest.model import BaseRegion
from tasp_cli.refine.navstep import avoid_base_radius, near_base
from tasp_cli.refine.result import Sampled
from tasp_cli.world.kinematics import _in_frame

ROOT = Path(__file__).parents[2]
FREE_BASE = ROOT / "manifests" / "bench" / "blocks_free_base.yaml"


def test_an_annulus_or_a_box_never_both_nor_neither() -> None:
    r = BaseRegion(relative_to="$obj", radius=(0.6, 0.97))
    assert r.x is None and r.radius == (0.6, 0.97)
    with pytest.raises(ValidationError, match="not both"):
        BaseRegion(relative_to="$obj", radius=(0.6, 0.97), x=(0.0, 1.0), y=(0.0, 1.0))
    with pytest.raises(ValidationError, match="needs 'x' and 'y'"):
        BaseRegion(relative_to="$obj", x=(0.0, 1.0))
    with pytest.raises(ValidationError, match="0 <= min"):
        BaseRegion(relative_to="$obj", radius=(-0.1, 0.5))


def test_the_annulus_is_sampled_uniformly_over_its_area() -> None:
    region = BaseRegion(relative_to="$obj", radius=(0.6, 0.97))
    rng = np.random.default_rng(0)
    pts = np.array([_in_frame(region, float(u), float(v)) for u, v in rng.uniform(size=(4000, 2))])
    r = np.hypot(pts[:, 0], pts[:, 1])
    assert r.min() >= 0.6 - 1e-9 and r.max() <= 0.97 + 1e-9
    # uniform over the area: r^2 is uniform between the radii squared
    assert np.mean(r ** 2) == pytest.approx((0.6 ** 2 + 0.97 ** 2) / 2, rel=0.02)
    ang = np.arctan2(pts[:, 1], pts[:, 0])
    assert np.histogram(ang, bins=4, range=(-math.pi, math.pi))[0].min() > 900


def _validate(path: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "tasp_cli.cli", "validate", str(path)],
                          capture_output=True, text=True, cwd=ROOT)


def test_a_region_with_both_forms_is_an_input_error_at_its_line(tmp_path: Path) -> None:
    assert _validate(FREE_BASE).returncode == 0
    text = FREE_BASE.read_text()
    bad = text.replace("radius: [0.6, 0.94]\n", "radius: [0.6, 0.94]\n          x: [0.0, 1.0]\n"
                       "          y: [0.0, 1.0]\n", 1)
    assert bad != text
    target = tmp_path / "manifests" / "bench" / "blocks_free_base.yaml"
    target.parent.mkdir(parents=True)
    target.write_text(bad.replace("../../robots/", f"{ROOT.as_posix()}/robots/"))
    res = _validate(target)
    assert res.returncode == 2, res.stderr
    line = next(i for i, ln in enumerate(bad.splitlines(), 1) if "radius:" in ln)
    assert f"blocks_free_base.yaml:{line}:" in res.stderr and "not both" in res.stderr
    assert "Traceback" not in res.stderr


def test_a_base_goal_taken_is_left_within_half_the_footprint() -> None:
    from tasp_cli.manifest.load import load_manifest

    base = load_manifest(FREE_BASE).model.robot.base
    radius = avoid_base_radius(base)
    assert radius == pytest.approx(0.3)            # (0.5 + 2 x 0.05 padding) / 2
    taken = frozenset({Sampled("base", (1.0, 0.0, 0.0))})
    assert near_base(np.array([1.2, 0.1, 2.0]), taken, radius)
    assert not near_base(np.array([1.0, 0.35, 0.0]), taken, radius)
    assert not near_base(np.array([1.0, 0.0, 0.0]), frozenset({Sampled("grasp", (1.0, 0.0))}),
                         radius)
