"""The same spec gives the same rows (apart from timings) and byte-identical bundles on
the local pool with 1 and 2 workers and on a real local Ray instance.

Slow: six planning processes and a Ray start (~5-15 s on 2 cores). Ray is the optional
extra ``tasp[ray]``; without it the Ray test is skipped, and CI installs it.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from batch_helpers import KUKA, REPO, batch, tables, without_timings

from tasp_cli.batch.run import Backend, BatchRequest, run_batch
from tasp_cli.batch.spec import BatchSpec
from tasp_cli.errors import UserError

SPEC = {"tasp": 1, "problems": ["problems/bench/kuka_cook.yaml"], "seeds": "0-1",
        "simulate": {"perturb": [0.01]}}


def bundle_bytes(run: Path, rows: list[dict]) -> dict[str, bytes]:
    """Every file of every bundle but bundle.json (which holds timings)."""
    out = {}
    for row in rows:
        root = run / row["bundle"]
        for f in sorted(root.rglob("*")):
            if f.is_file() and f.name != "bundle.json":
                out[f"{row['key']}/{f.relative_to(root)}"] = f.read_bytes()
    return out


@pytest.fixture(scope="module")
def local_one(tmp_path_factory: pytest.TempPathFactory) -> Path:
    run = tmp_path_factory.mktemp("local1")
    report = run_batch(BatchRequest(BatchSpec.model_validate(SPEC), REPO, run, jobs=1))
    assert report.counts == {"ok": 2}
    return run


@pytest.mark.slow
def test_one_and_two_workers_agree(local_one: Path, tmp_path: Path,
                                   capsys: pytest.CaptureFixture[str],
                                   monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(REPO)  # the short form, from where the spec's paths start
    code, _, err = batch(capsys, KUKA.relative_to(REPO), "--seeds", "0-1", "--perturb",
                         "0.01", "-j", "2", "-o", tmp_path)
    assert code == 0, err
    one, two = tables(local_one), tables(tmp_path)
    assert [r["key"] for r in one] == [r["key"] for r in two]
    assert without_timings(one) == without_timings(two)
    assert bundle_bytes(local_one, one) == bundle_bytes(tmp_path, two)


@pytest.mark.slow
def test_ray_agrees_with_the_local_pool(local_one: Path, tmp_path: Path) -> None:
    ray = pytest.importorskip("ray", reason="Ray is the optional extra tasp[ray]")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             logging_level="ERROR")
    try:
        report = run_batch(BatchRequest(BatchSpec.model_validate(SPEC), REPO, tmp_path,
                                        backend=Backend.ray))
        assert ray.is_initialized(), "a Ray instance the caller started is left running"
    finally:
        ray.shutdown()
    assert report.counts == {"ok": 2} and report.ran == 2
    local, remote = tables(local_one), tables(tmp_path)
    assert without_timings(local) == without_timings(remote)
    assert bundle_bytes(local_one, local) == bundle_bytes(tmp_path, remote)


def test_ray_missing_is_a_clear_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                                      ) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # what an install without the extra sees
    req = BatchRequest(BatchSpec.model_validate(SPEC), REPO, tmp_path, backend=Backend.ray)
    with pytest.raises(UserError, match=r"pip install 'tasp\[ray\]'"):
        run_batch(req)
    assert not any(tmp_path.iterdir()), "nothing is written without Ray"


@pytest.mark.slow  # importing Ray and looking for a cluster: ~10 s
def test_no_cluster_is_said_before_anything_is_written(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    pytest.importorskip("ray", reason="Ray is the optional extra tasp[ray]")
    if Path("/tmp/ray/ray_current_cluster").exists():
        pytest.skip("a Ray cluster runs on this machine: --address auto would join it")
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    run = tmp_path / "run"
    code, _, err = batch(capsys, KUKA, "-o", run, "--backend", "ray", "--address", "auto")
    assert code == 2 and "cannot connect to Ray at 'auto'" in err, err
    assert not run.exists()
