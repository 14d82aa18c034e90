"""`tasp simulate --record` on the Spot bundle (issue 14): every keyframe shows the robot
(its pixels in PyBullet's segmentation mask cover a share of the picture), is at least
640x480, differs from the frame kept before it, and the GIF has one captioned frame per
keyframe. The keyframes are kept under .ci/artifacts/record/ (TASP_ARTIFACTS overrides).
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

from tasp_cli.simulate.run import simulate
from tasp_cli.simulate.settings import SimulateRequest

REPO = Path(__file__).resolve().parents[2]
ARTIFACTS = Path(os.environ.get("TASP_ARTIFACTS", REPO / ".ci" / "artifacts")) / "record"
#: The least share of a keyframe the robot must cover.
MIN_ROBOT_SHARE = 0.01


@pytest.mark.slow
def test_every_spot_keyframe_shows_the_robot(spot_bundle: Path, tmp_path: Path) -> None:
    from PIL import Image

    out = tmp_path / "record"
    report = simulate(SimulateRequest(spot_bundle, record=out))
    assert report.success
    index = json.loads((out / "keyframes.json").read_text())
    frames = index["frames"]
    assert len(frames) + len(index["dropped"]) == 2 * len(report.steps)
    labels = [f["label"] for f in frames] + index["dropped"]
    for st in report.steps:    # every step is pictured before and after (or its duplicate)
        assert {f"step {st.index + 1} before", f"step {st.index + 1} after"} <= set(labels)
    shares = {f["file"]: f["robot_share"] for f in frames}
    assert min(shares.values()) > MIN_ROBOT_SHARE, shares
    previous = None
    for f in frames:
        raw = (out / f["file"]).read_bytes()
        assert raw != previous, f"{f['file']} repeats the frame before it"
        previous = raw
        with Image.open(out / f["file"]) as img:
            assert img.size[0] >= 640 and img.size[1] >= 480
        assert f["caption"].startswith(f"{f['label'].split()[1]}. ")   # "5. Pick(...)"
    with Image.open(out / "run.gif") as gif:
        assert gif.n_frames == len(frames) and gif.size == (640, 480 + 26)
    shutil.rmtree(ARTIFACTS, ignore_errors=True)
    shutil.copytree(out, ARTIFACTS)


@pytest.mark.slow
def test_a_frame_like_the_last_is_dropped(spot_bundle: Path, tmp_path: Path) -> None:
    from tasp_cli.bundle.reader import read_bundle
    from tasp_cli.refine.verify import load_inputs
    from tasp_cli.simulate.record import Recorder
    from tasp_cli.world.physics import PhysicsWorld

    b = read_bundle(spot_bundle)
    rec = Recorder(tmp_path / "r", (320, 240))
    with PhysicsWorld(load_inputs(b)) as sim:
        rec.frame(sim, "step 1 before", b.plan.steps[0])
        rec.frame(sim, "step 1 after", b.plan.steps[0])     # nothing moved, same view
        rec.frame(sim, "step 2 before", b.plan.steps[1])    # framed on the door
    assert [f.label for f in rec.frames] == ["step 1 before", "step 2 before"]
    assert rec.dropped == ["step 1 after"]
