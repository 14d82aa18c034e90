"""`tasp view` in a real browser (issue 14): Debian's headless Chromium opens the page from
file:// with every host name unresolvable (so nothing could load from a network), waits
for the scene (the page sets data-tasp-ready on <body> once drawn), and takes
screenshots at two timeline positions with the robot painted in one flat colour
(#mask=robot): the robot's pixels must have moved, and the step list must name every
step. The screenshots are kept under .ci/artifacts/view/ (TASP_ARTIFACTS overrides).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from bundles import edit_plan

from tasp_cli.cli import _run

REPO = Path(__file__).resolve().parents[2]
ARTIFACTS = Path(os.environ.get("TASP_ARTIFACTS", REPO / ".ci" / "artifacts")) / "view"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
SIZE = (1200, 760)

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(CHROMIUM is None, reason="no chromium on PATH: `apt-get install "
                       "chromium` (.ci/run installs it when absent)"),
]


def chromium(tmp: Path, url: str, *args: str) -> subprocess.CompletedProcess[str]:
    cmd = [str(CHROMIUM), "--headless", "--no-sandbox", "--use-angle=swiftshader",
           "--enable-unsafe-swiftshader", "--host-resolver-rules=MAP * ~NOTFOUND",
           f"--user-data-dir={tmp / 'profile'}", "--no-first-run", "--disable-extensions",
           f"--window-size={SIZE[0]},{SIZE[1]}", "--virtual-time-budget=4000",
           "--enable-logging=stderr", "--v=0", *args, url]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=180, check=False)


def dom(tmp: Path, page: Path, fragment: str) -> str:
    res = chromium(tmp, f"{page.as_uri()}#{fragment}", "--dump-dom")
    assert 'data-tasp-ready="1"' in res.stdout, res.stderr[-2000:]
    errors = [line for line in res.stderr.splitlines()
              if "CONSOLE" in line and ("Uncaught" in line or "Error" in line)]
    assert errors == []     # the page's script ran without an error (console on stderr)
    return res.stdout


def screenshot(tmp: Path, page: Path, fragment: str, name: str) -> np.ndarray:
    from PIL import Image

    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    png = ARTIFACTS / name
    png.unlink(missing_ok=True)
    res = chromium(tmp, f"{page.as_uri()}#{fragment}", f"--screenshot={png}")
    assert png.is_file(), res.stderr[-2000:]
    with Image.open(png) as img:
        return np.asarray(img.convert("RGB"))


def robot_pixels(rgb: np.ndarray) -> np.ndarray:
    """The flat magenta of #mask=robot (unlit, so exact up to antialiasing)."""
    r, g, b = (rgb[..., k].astype(int) for k in range(3))
    return (r > 220) & (b > 220) & (g < 40)


def view(capsys: pytest.CaptureFixture[str], bundle: Path, out: Path, *extra: str
         ) -> dict[str, Any]:
    capsys.readouterr()
    code = _run(["view", str(bundle), "-o", str(out), "--format", "json", *extra])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0, doc
    return doc["data"]


def test_the_page_plays_the_plan_in_chromium(capsys: pytest.CaptureFixture[str],
                                            spot_bundle: Path, tmp_path: Path) -> None:
    page = tmp_path / "spot.html"
    data = view(capsys, spot_bundle, page)
    plan = json.loads((spot_bundle / "plan.json").read_text())
    html = page.read_text()
    assert not re.search(r"<(script|link|img|iframe)[^>]+(src|href)=", html)

    text = dom(tmp_path, page, "t=0&play")
    listed = re.findall(r'<li data-step="(\d+)"[^>]*><span class="skill">\d+\. ([^<]+)</span>'
                        r"\(([^)]*)\)", text)
    assert [(int(n), s, a) for n, s, a in listed] == [
        (st["index"] + 1, st["skill"], ", ".join(st["args"])) for st in plan["steps"]]

    # two moments the robot is in different places: the start, and halfway through the
    # last navigation step
    nav = [s for s in json.loads(_data_json(html))["steps"]
           if s["segments"][0]["kind"] == "navigate"]
    t2 = (nav[-1]["t0"] + nav[-1]["t1"]) / 2
    first = robot_pixels(screenshot(tmp_path, page, "t=0&mask=robot", "spot_t0_mask.png"))
    second = robot_pixels(screenshot(tmp_path, page, f"t={t2:.3f}&mask=robot",
                                     f"spot_t{t2:.0f}_mask.png"))
    assert first.sum() > 300 and second.sum() > 300, (first.sum(), second.sum())
    centre = [np.argwhere(m).mean(axis=0) for m in (first, second)]
    assert float(np.linalg.norm(centre[1] - centre[0])) > 30.0
    overlap = (first & second).sum() / min(first.sum(), second.sum())
    assert overlap < 0.5
    screenshot(tmp_path, page, f"t={t2:.3f}", f"spot_t{t2:.0f}.png")   # as people see it
    assert data["bytes"] == len(page.read_bytes()) and data["steps"] == len(plan["steps"])


def test_a_failed_report_highlights_the_failed_step(capsys: pytest.CaptureFixture[str],
                                                    spot_bundle: Path, tmp_path: Path
                                                    ) -> None:
    bundle = Path(shutil.copytree(spot_bundle, tmp_path / "tampered"))

    def into_the_wall(plan: dict[str, Any]) -> None:   # step 1, GoTo(p_d1_a), via a wall
        seg = plan["steps"][0]["segments"][0]
        first, last = seg["points"][0], seg["points"][-1]
        wall = {"positions": [0.0, 1.75, 0.0], "velocities": [0.0] * 3,   # wall_mid_north
                "accelerations": [0.0] * 3, "time_from_start": 1.0}
        last["time_from_start"] = 2.0
        seg["points"] = [first, wall, last]

    edit_plan(bundle, into_the_wall)
    capsys.readouterr()
    assert _run(["simulate", str(bundle), "--format", "json"]) == 4
    report = tmp_path / "report.json"
    report.write_text(capsys.readouterr().out)
    assert json.loads(report.read_text())["data"]["failed_step"] == 1

    page = tmp_path / "failed.html"
    assert view(capsys, bundle, page, "--report", str(report))["failed_step"] == 1
    text = dom(tmp_path, page, "step=1")
    items = re.findall(r'<li data-step="(\d+)"(?: class="([^"]*)")?', text)
    assert len(items) == len(json.loads((bundle / "plan.json").read_text())["steps"])
    assert [n for n, cls in items if "failed" in cls.split()] == ["1"]
    assert all(("not-run" in cls.split()) == (int(n) > 1) for n, cls in items)
    banner = re.search(r'<div id="banner" class="active">([^<]*)</div>', text)
    assert banner and "failed at step 1, GoTo(" in banner.group(1)
    screenshot(tmp_path, page, "step=1", "spot_failed_step1.png")


def _data_json(html: str) -> str:
    m = re.search(r'<script type="application/json" id="tasp-data">(.*?)</script>', html,
                  re.S)
    assert m
    return m.group(1)
