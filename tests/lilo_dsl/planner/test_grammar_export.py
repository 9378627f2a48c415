"""Exported grammars load in llguidance and XGrammar (python-lark is not claimed: with whitespace written
out, its expansion of optional items grows past use); sentences of the specialised grammar check clean
against their scene; every task is in its scene's specialised language (as llguidance reads the Lark
export). What the engines themselves generate: test_engine_generation."""

from __future__ import annotations

import importlib.util
from functools import cache
from pathlib import Path

import lark
import pytest

from lilo_dsl.check import check_text
from lilo_dsl.parser import parse
from lilo_dsl.planner.emit import to_gbnf, to_lark
from lilo_dsl.planner.engines import Llguidance, accepts
from lilo_dsl.planner.generate import generate
from lilo_dsl.planner.gmodel import GrammarModel, generic
from lilo_dsl.planner.specialise import specialise
from lilo_dsl.scene import load_scene
from lilo_dsl.skills import load_library
from lilo_dsl.worlds import Worlds

ROOT = Path(__file__).resolve().parents[3]
SCENES = sorted((ROOT / "tasks" / "scenes").glob("*.yaml"))
LIBERO = load_library(ROOT / "skills" / "libero.yaml")
DECODER_CODES = {"L001", "L002", "L003", "L101", "L102", "L103", "L104", "L201", "L202", "L203"}


def models() -> list[tuple[str, GrammarModel]]:
    out = [("generic", generic()), ("libero", specialise(LIBERO, None))]
    for path in SCENES:
        scene = load_scene(path)
        out.append((path.stem, specialise(LIBERO, scene)))
        out.append((path.stem + "-free", specialise(LIBERO, scene, hand=False)))
    return out


MODELS = models()
_BY_NAME = dict(MODELS)


class _Exported:
    """The Lark export of a model as llguidance reads it: ``parse`` raises on what it does not accept."""

    def __init__(self, text: str) -> None:
        self.grammar = Llguidance("lark", text)

    def parse(self, text: str) -> None:
        if not accepts(self.grammar, text):
            raise lark.exceptions.LarkError(f"the exported grammar does not accept {text!r}")


@cache
def parser_for(name: str) -> _Exported:
    """llguidance holding the Lark export of a model, built once."""
    return _Exported(to_lark(_BY_NAME[name]))


@pytest.mark.parametrize(("name", "model"), MODELS, ids=[n for n, _ in MODELS])
def test_lark_export_writes_whitespace_out(name: str, model: GrammarModel) -> None:
    text = to_lark(model)
    assert "%ignore" not in text and text.count("start: WS? program WS?") == 1


def test_generic_export_accepts_what_the_parser_accepts() -> None:
    exported = parser_for("generic")
    for seed in range(60):
        text = generate(generic(), seed)
        assert parse(text).program is not None, text
        exported.parse(text)
    for path in sorted((ROOT / "tasks").rglob("*.lilo")):
        exported.parse(path.read_text(encoding="utf-8"))
    for bad in ("pick(x) => place(x, y)", "pick(x,) -> place(x y)", "pick(x"):
        with pytest.raises(lark.exceptions.LarkError):
            exported.parse(bad)


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_random_programs_of_the_specialised_grammar_check_clean(path: Path) -> None:
    worlds = Worlds()
    for hand in (True, False):
        name = path.stem if hand else path.stem + "-free"
        model = _BY_NAME[name]
        parser = parser_for(name)
        for seed in range(25):
            text = generate(model, seed)
            if seed < 5:
                parser.parse(text)
            result = check_text(text, worlds=worlds, scene_path=path)
            codes = {d.code for d in result.diagnostics}
            if hand:
                assert result.ok and not codes, (codes, text)
            else:
                assert not codes & DECODER_CODES, (codes, text)


@cache
def task_parser(scene: Path, library: str) -> _Exported:
    """The parser of the grammar specialised to ``scene`` and ``skills/<library>.yaml``."""
    if library == "libero" and scene.stem in _BY_NAME:
        return parser_for(scene.stem)
    lib = load_library(ROOT / "skills" / f"{library}.yaml")
    return _Exported(to_lark(specialise(lib, load_scene(scene))))


def test_every_task_is_in_its_scenes_specialised_language() -> None:
    paths = sorted((ROOT / "tasks").rglob("*.lilo"))
    assert len(paths) >= 21
    for path in paths:
        text = path.read_text(encoding="utf-8")
        program = parse(text).program
        assert program is not None
        skills = program.header("skills")
        scene = path.parent / "scenes" / f"{program.header('scene').name.name}.yaml"
        body = "\n".join(ln for ln in text.splitlines() if not ln.startswith("task "))
        task_parser(scene, skills.name.name if skills else "libero").parse(body)


def test_specialised_grammar_rejects_unknown_skill_arity_object_and_hand_errors() -> None:
    path = ROOT / "tasks" / "scenes" / "kitchen_org.yaml"
    assert path.is_file()
    parser = parser_for("kitchen_org")
    parser.parse("pick(black_bowl_1) -> place(black_bowl_1, plate_1)")
    for bad in (
        "grab(black_bowl_1) -> place(black_bowl_1, plate_1)",  # unknown skill
        "pick(black_bowl_1, plate_1) -> place(black_bowl_1, plate_1)",  # arity
        "pick(black_bowl_9) -> place(black_bowl_9, plate_1)",  # unknown object
        "pick(black_bowl) -> place(black_bowl, plate_1)",  # ambiguous category
        "pick(plate_1) -> place(plate_1, basket_1)",  # kinds: a plate is not graspable
        "pick(black_bowl_1) -> place(black_bowl_2, plate_1)",  # hand holds another object
        "pick(black_bowl_1)",  # ends holding
        "place(black_bowl_1, plate_1, relation=under)",  # bad choice
    ):
        with pytest.raises(lark.exceptions.LarkError):
            parser.parse(bad)


def test_gbnf_has_root_and_no_left_recursion() -> None:
    for _, model in MODELS:
        text = to_gbnf(model)
        rules = dict(line.split(" ::= ", 1) for line in text.splitlines() if " ::= " in line)
        assert "root" in rules
        for name, body in rules.items():
            assert not body.startswith(name + " ") and body != name, name


@pytest.mark.skipif(importlib.util.find_spec("llguidance") is None, reason="llguidance is not installed")
def test_llguidance_accepts_lark_and_gbnf_exports() -> None:
    import llguidance
    from llguidance import LLMatcher

    for name, model in MODELS:
        for fmt, text in (("lark", to_lark(model)), ("gbnf", to_gbnf(model))):
            error = LLMatcher.validate_grammar(llguidance.grammar_from(fmt, text))
            assert error == "", (name, fmt, error)


@pytest.mark.skipif(importlib.util.find_spec("xgrammar") is None, reason="xgrammar is not installed")
def test_xgrammar_reads_the_exports_and_accepts_what_the_checker_accepts() -> None:
    xgr = pytest.importorskip("xgrammar")
    from xgrammar.testing import _is_grammar_accept_string as accepts

    generic_gbnf = xgr.Grammar.from_ebnf(to_gbnf(generic()))
    generic_lark = xgr.Grammar.from_lark(to_lark(generic()))
    for path in sorted((ROOT / "tasks").rglob("*.lilo"))[:3]:
        text = path.read_text(encoding="utf-8")
        assert accepts(generic_gbnf, text), path
        assert accepts(generic_lark, text), path  # a leading comment and blank lines too
    for seed in range(10):
        text = generate(generic(), seed)
        assert accepts(generic_gbnf, text), text
    assert not accepts(generic_gbnf, "pick(x) -> place(x basket)")
    name = "kitchen_org"
    special = xgr.Grammar.from_ebnf(to_gbnf(_BY_NAME[name]))
    for seed in range(10):
        assert accepts(special, generate(_BY_NAME[name], seed))
    assert accepts(special, "pick(black_bowl_1) -> place(black_bowl_1, plate_1)")
    assert not accepts(special, "pick(black_bowl_1) -> place(black_bowl_2, plate_1)")
    assert not accepts(special, "pick(plate_1) -> place(plate_1, basket_1)")


@pytest.mark.parametrize(
    ("text", "ok"),
    [
        *[("30s", True), ("0.5s", True), ("0.05s", True), ("1.25s", True), ("500ms", True)],
        *[("0s", False), ("0.0s", False), ("0.00ms", False), ("-1s", False), ("00s", False)],
    ],
)
def test_time_terminal_is_positive_as_the_checker_requires(text: str, ok: bool) -> None:
    import re

    from lilo_dsl.planner.specialise import TERMINALS

    assert bool(re.fullmatch(TERMINALS["TIME"], text)) is ok
    program = f"scene table_org\npick(basket_1) [timeout={text}]\n"
    typed = check_text(program, base_dir=ROOT / "tasks")
    refused = any(d.code == "L103" for d in typed.diagnostics)
    assert refused is not ok
