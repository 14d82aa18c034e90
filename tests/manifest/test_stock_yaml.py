"""Every shipped YAML file and every YAML example in the docs is plain YAML 1.2.

Why: editors' language servers, linters, pre-commit hooks and users' scripts read tasp
files with stock parsers. Each file must load with PyYAML's ``safe_load`` and with a
stock ruamel.yaml safe loader (no patched scanner) to the same data as tasp's own
loader (fast path included) gives.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path
from typing import Any

import pytest
import yaml
from ruamel.yaml import YAML

from tasp_cli.manifest.yamlio import loads

ROOT = Path(__file__).resolve().parents[2]
BROKEN = "tests/manifest/broken/"


def _shipped() -> list[Path]:
    out = subprocess.run(["git", "ls-files", "*.yaml", "*.yml"], cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout.split()
    return [ROOT / f for f in out if not f.startswith(BROKEN)]


def _doc_examples() -> list[tuple[str, str]]:
    out = []
    for md in sorted([*ROOT.glob("docs/*.md"), ROOT / "README.md"]):
        for i, m in enumerate(re.finditer(r"```ya?ml\n(.*?)```", md.read_text(), re.S)):
            out.append((f"{md.name}#{i + 1}", m.group(1)))
    return out


def _stock(text: str) -> tuple[Any, Any]:
    return yaml.safe_load(text), YAML(typ="safe", pure=True).load(text)


SHIPPED = _shipped()
EXAMPLES = _doc_examples()


def test_the_corpus_is_not_empty() -> None:
    assert len(SHIPPED) >= 10 and len(EXAMPLES) >= 3


@pytest.mark.parametrize("path", SHIPPED, ids=[str(p.relative_to(ROOT)) for p in SHIPPED])
def test_shipped_file_reads_the_same_with_stock_parsers(path: Path) -> None:
    text = path.read_text()
    pyyaml, ruamel = _stock(text)
    assert pyyaml == ruamel
    assert loads(text, path).data == pyyaml


@pytest.mark.parametrize(("name", "text"), EXAMPLES, ids=[n for n, _ in EXAMPLES])
def test_doc_example_reads_the_same_with_stock_parsers(name: str, text: str) -> None:
    pyyaml, ruamel = _stock(text)
    assert pyyaml == ruamel, name
    if pyyaml is not None:  # a comment-only example (the schema modeline)
        assert loads(text, Path("example.yaml")).data == pyyaml, name


def test_pddl_style_params_are_not_yaml_and_tasp_shows_the_fix() -> None:
    """The notation tasp left behind: stock parsers refuse it; tasp names the fix."""
    from tasp_cli.errors import InputError

    text = "a: {to: ?to, at: robot_at}\n"
    with pytest.raises(yaml.YAMLError):
        yaml.safe_load(text)
    with pytest.raises(InputError) as info:
        loads(text, Path("x.yaml"))
    [diag] = info.value.diagnostics
    assert "write '$to' instead of '?to'" in diag.message
    assert diag.location is not None and diag.location.column == 9
