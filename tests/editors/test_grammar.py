"""The TextMate grammar and the VS Code extension: every regex compiles in Oniguruma and a sample
tokenises into the expected scopes (vscode-textmate under node, as VS Code runs it); the extension's
manifest points at files that exist, and its copy of the grammar is the grammar."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest

from lilo_dsl.parser import parse

ROOT = Path(__file__).resolve().parents[2]
EDITORS = ROOT / "editors"
GRAMMAR = EDITORS / "lilo.tmLanguage.json"
VSCODE = EDITORS / "vscode"
TOKENIZER = EDITORS / "test"


def test_the_extensions_grammar_is_the_grammar() -> None:
    assert (VSCODE / "syntaxes" / "lilo.tmLanguage.json").read_bytes() == GRAMMAR.read_bytes()
    assert json.loads(GRAMMAR.read_text(encoding="utf-8"))["scopeName"] == "source.lilo"


def test_the_extension_manifest_names_files_that_exist() -> None:
    manifest = json.loads((VSCODE / "package.json").read_text(encoding="utf-8"))
    assert (VSCODE / manifest["main"]).is_file()
    (language,) = manifest["contributes"]["languages"]
    (grammar,) = manifest["contributes"]["grammars"]
    assert language["id"] == grammar["language"] == "lilo" and language["extensions"] == [".lilo"]
    assert (VSCODE / grammar["path"]).is_file() and grammar["scopeName"] == "source.lilo"
    config = json.loads((VSCODE / language["configuration"]).read_text(encoding="utf-8"))
    assert config["comments"]["lineComment"] == "#"
    assert "vscode-languageclient" in manifest["dependencies"]
    assert "lsp" in (VSCODE / manifest["main"]).read_text(encoding="utf-8")


def _tokenise(program: Path, tmp_path: Path) -> dict[str, Any]:
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed")
    if not (TOKENIZER / "node_modules" / "vscode-textmate").is_dir():
        pytest.skip("vscode-textmate is not installed (npm ci --prefix editors/test)")
    done = subprocess.run(
        [
            node,
            str(TOKENIZER / "tokenize.mjs"),
            str(GRAMMAR),
            str(program),
            "--html",
            str(tmp_path / "h.html"),
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    result: dict[str, Any] = json.loads(done.stdout)
    return result


def _scopes(result: dict[str, Any], line: int) -> list[tuple[str, str]]:
    """(text, innermost scope) of the non-blank tokens of 0-based ``line``."""
    return [(t["text"], t["scopes"][-1]) for t in result["lines"][line] if t["text"].strip()]


def test_every_regex_compiles_and_the_sample_gets_its_scopes(tmp_path: Path) -> None:
    result = _tokenise(TOKENIZER / "sample.lilo", tmp_path)
    assert result["compiled"] >= 30
    assert _scopes(result, 0) == [(_line(0), "comment.line.number-sign.lilo")]
    assert _scopes(result, 1)[:2] == [
        ("task", "keyword.other.header.lilo"),
        ("sample", "entity.name.type.task.lilo"),
    ]
    assert ('\\"', "constant.character.escape.lilo") in _scopes(result, 1)
    goal = _scopes(result, 4)
    assert ("in", "support.function.predicate.lilo") in goal and (
        "not",
        "keyword.operator.logical.lilo",
    ) in goal
    assert ("tomato_sauce_1", "variable.other.object.lilo") in goal
    assert ("on", "support.function.predicate.lilo") in _scopes(result, 5)
    budget = _scopes(result, 6)
    assert ("300", "constant.numeric.lilo") in budget and ("s", "keyword.other.unit.lilo") in budget
    step = _scopes(result, 8)
    assert step[0] == ("pick", "entity.name.function.skill.lilo")
    assert ("on_fail", "variable.parameter.lilo") in step and ("retry", "constant.other.choice.lilo") in step
    place = _scopes(result, 9)
    assert place[:2] == [("->", "keyword.operator.chain.lilo"), ("place", "entity.name.function.skill.lilo")]
    assert ("in", "constant.other.choice.lilo") in place
    assert place[-1] == ("# trailing comment", "comment.line.number-sign.lilo")
    group = _scopes(result, 10)
    assert ("{", "punctuation.section.group.begin.lilo") in group and (
        "}",
        "punctuation.section.group.end.lilo",
    ) in group
    alternatives = _scopes(result, 11)
    assert ("|", "keyword.operator.alternative.lilo") in alternatives
    assert ("open", "entity.name.function.skill.lilo") in alternatives  # a skill here, a predicate in a goal
    assert (tmp_path / "h.html").read_text(encoding="utf-8").count('<span class="n">') == len(result["lines"])


def _line(i: int) -> str:
    return (TOKENIZER / "sample.lilo").read_text(encoding="utf-8").split("\n")[i]


def test_every_task_program_tokenises_with_no_name_left_unscoped(tmp_path: Path) -> None:
    for program in sorted((ROOT / "tasks").glob("*.lilo")):
        result = _tokenise(program, tmp_path)
        for tokens in result["lines"]:
            for t in tokens:
                if t["text"].strip():
                    assert len(t["scopes"]) > 1, (program.name, t)
        parsed = parse(program.read_text(encoding="utf-8"))
        assert parsed.program is not None and parsed.program.chain is not None
        first_step = parsed.source.position(parsed.program.chain.start)[0] - 1
        assert _scopes(result, first_step)[0][1] == "entity.name.function.skill.lilo", program.name
