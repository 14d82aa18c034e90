"""The batch spec: located errors, seed ranges, expansion, content keys, the schema copy.

No planning here: these are the checks that run before any item does.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from tasp_cli.batch.items import expand
from tasp_cli.batch.spec import BatchSpec, json_schema_text, load_spec, parse_seeds
from tasp_cli.cli import _run
from tasp_cli.errors import InputError

REPO = Path(__file__).resolve().parents[2]
KUKA = REPO / "problems" / "bench" / "kuka_cook.yaml"
EXAMPLE = REPO / "examples" / "batch" / "shipped.yaml"


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def copy_kuka(dst: Path) -> Path:
    """kuka_cook with its manifest and robot, laid out as in the repository."""
    for rel in ("problems/bench/kuka_cook.yaml", "manifests/bench/kuka_cook.yaml",
                "robots/kuka_iiwa_gripper.urdf"):
        (dst / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(REPO / rel, dst / rel)
    return dst / "problems" / "bench" / "kuka_cook.yaml"


@pytest.mark.parametrize(("text", "seeds"), [
    ("1-3", [1, 2, 3]), ("0-2,9", [0, 1, 2, 9]), ("4", [4]), (7, [7]),
    ([3, 1, 3], [1, 3]), (" 2 - 3 , 5 ", [2, 3, 5])])
def test_seed_ranges(text: object, seeds: list[int]) -> None:
    assert parse_seeds(text) == seeds
    assert BatchSpec.model_validate({"tasp": 1, "problems": ["p.yaml"],
                                     "seeds": text}).seeds == seeds


def test_errors_are_located_with_did_you_mean(tmp_path: Path) -> None:
    spec = write(tmp_path / "spec.yaml", "tasp: 1\nproblems:\n  - path: p.yaml\n"
                 "    plan: {time_limt: 3}\nseeds: 1-x\nsimulate:\n  perturb: [-1]\n"
                 "limts: {}\n")
    with pytest.raises(InputError) as exc:
        load_spec(spec)
    got = [(d.location.line, d.location.column, d.code) for d in exc.value.diagnostics]
    assert got == [(4, 12, "unknown-key"), (5, 8, "invalid"), (7, 13, "out-of-range"),
                   (8, 1, "unknown-key")]
    text = str(exc.value)
    assert "did you mean 'time_limit'" in text and "did you mean 'limits'" in text
    assert "'1-x' is not a seed range" in text


def test_missing_version_and_glob_matching_nothing(tmp_path: Path, capsys:
                                                   pytest.CaptureFixture[str]) -> None:
    spec = write(tmp_path / "spec.yaml", "problems: [x.yaml]\n")
    assert _run(["batch", str(spec)]) == 2
    assert "missing 'tasp: 1'" in capsys.readouterr().err
    write(spec, "tasp: 1\nproblems:\n  - nothere/*.yaml\n")
    assert _run(["batch", str(spec), "-o", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert f"{spec.name}:3:5: error: 'nothere/*.yaml' matches no file" in err.replace(
        str(tmp_path) + "/", "")
    assert not (tmp_path / "run").exists(), "nothing is written for an invalid spec"


def test_short_form_options_are_refused_beside_a_spec(tmp_path: Path, capsys:
                                                      pytest.CaptureFixture[str]) -> None:
    spec = write(tmp_path / "spec.yaml", f"tasp: 1\nproblems: ['{KUKA}']\n")
    assert _run(["batch", str(spec), "--seeds", "1-2", "--perturb", "0.1"]) == 2
    err = capsys.readouterr().err
    assert "--seeds, --perturb set what the spec file says" in err
    assert _run(["batch", str(KUKA), "--seeds", "9-3"]) == 2
    assert "invalid --seeds: seed range '9-3' ends below its start" in capsys.readouterr().err


def test_expansion_order_overrides_and_dedup(tmp_path: Path) -> None:
    problem = copy_kuka(tmp_path)
    spec = BatchSpec.model_validate({
        "tasp": 1, "seeds": "0-1", "plan": {"time_limit": 30},
        "problems": ["problems/bench/*.yaml", "problems/bench/kuka_cook.yaml",
                     {"path": "problems/bench/kuka_cook.yaml", "seeds": [5],
                      "plan": {"anytime": True}, "limits": {"timeout": 9}}]})
    items = expand(spec, tmp_path)
    assert [(i.display, i.seed) for i in items] == [
        ("problems/bench/kuka_cook.yaml", 0), ("problems/bench/kuka_cook.yaml", 1),
        ("problems/bench/kuka_cook.yaml", 5)]           # the second entry repeats the first
    assert items[2].plan == {"time_limit": 30, "anytime": True}
    assert items[2].limits.timeout_s == 9 and items[0].limits.timeout_s == 600
    assert items[0].problem == str(problem)


def test_keys_follow_content_not_place(tmp_path: Path) -> None:
    """The key changes with any input file's bytes, an option or the seed, and not when
    the same files lie elsewhere."""
    a, b = tmp_path / "a", tmp_path / "b"
    copy_kuka(a)
    copy_kuka(b)
    spec = BatchSpec.model_validate({"tasp": 1, "problems": ["problems/bench/*.yaml"],
                                     "seeds": [0, 1]})
    ka = [i.key for i in expand(spec, a)]
    assert ka == [i.key for i in expand(spec, b)]
    assert len(set(ka)) == 2
    urdf = b / "robots" / "kuka_iiwa_gripper.urdf"
    urdf.write_text(urdf.read_text() + "<!-- changed -->\n")
    assert [i.key for i in expand(spec, b)] != ka      # a file the problem reads
    limited = spec.model_copy(update={"plan": spec.plan.model_copy(
        update={"time_limit": 5.0})})
    assert [i.key for i in expand(limited, a)] != ka   # an option
    relimited = spec.model_copy(update={"limits": spec.limits.model_copy(
        update={"timeout": 5.0})})
    assert [i.key for i in expand(relimited, a)] == ka  # limits are not part of it


def test_schema_copy_is_current_and_example_satisfies_it() -> None:
    jsonschema = pytest.importorskip("jsonschema")
    copy = (REPO / "docs" / "batch.schema.json").read_text()
    assert copy == json_schema_text(), "run: tasp schema --kind batch -o docs/batch.schema.json"
    schema = json.loads(copy)
    jsonschema.Draft202012Validator.check_schema(schema)
    from tasp_cli.manifest.yamlio import load

    jsonschema.validate(load(EXAMPLE).data, schema)
    # the two Spot problems, bimanual and the five in problems/bench, 5 seeds each
    assert len(expand(load_spec(EXAMPLE).spec, EXAMPLE.parent)) == 8 * 5


def test_cli_schema_batch(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(["schema", "--kind", "batch"]) == 0
    assert json.loads(capsys.readouterr().out)["title"] == "tasp batch spec"


def test_the_documented_spec_is_valid(tmp_path: Path) -> None:
    """docs/batch.md's example spec, every key of the format, stays true to the model."""
    text = (REPO / "docs" / "batch.md").read_text()
    block = text.split("```yaml\n", 1)[1].split("```", 1)[0]
    spec = load_spec(write(tmp_path / "doc.yaml", block)).spec
    assert spec.seeds == list(range(20)) and spec.simulate is not None
    documented = {line.split(":")[0].strip() for line in block.splitlines()
                  if ":" in line and not line.lstrip().startswith(("#", "-"))}
    for model in (BatchSpec, *(type(getattr(spec, k)) for k in ("plan", "simulate",
                                                                "limits"))):
        assert set(model.model_fields) <= documented, model.__name__
