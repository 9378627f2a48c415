"""What real engines generate from the exports: programs drawn character by character under llguidance's
and XGrammar's masks (uniform among the allowed characters, lilo_dsl/planner/engines.py), 200 per engine ×
format × scene, every one of which must check clean against its scene; and the strings the engines must
let through or stop (leading comments and blanks; word tokens run together; a comment cut short)."""

from __future__ import annotations

import importlib.util
from functools import cache
from pathlib import Path

import pytest

from lilo_dsl.check import check_text
from lilo_dsl.planner.emit import to_gbnf, to_lark
from lilo_dsl.planner.engines import Llguidance, Xgrammar, accepts, engine, sample
from lilo_dsl.planner.specialise import specialise
from lilo_dsl.scene import load_scene
from lilo_dsl.skills import load_library
from lilo_dsl.worlds import Worlds

ROOT = Path(__file__).resolve().parents[3]
SCENES = ("stove_moka", "kitchen_org", "two_mugs")
ENGINES = [
    pytest.param(name, marks=pytest.mark.skipif(importlib.util.find_spec(name) is None, reason=f"no {name}"))
    for name in ("llguidance", "xgrammar")
]
PROGRAMS = 200


@cache
def loaded(name: str, fmt: str, scene: str) -> Llguidance | Xgrammar:
    model = specialise(load_library(ROOT / "skills" / "libero.yaml"), load_scene(_scene(scene)))
    return engine(name, fmt, to_lark(model) if fmt == "lark" else to_gbnf(model))


def _scene(name: str) -> Path:
    return ROOT / "tasks" / "scenes" / f"{name}.yaml"


@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("fmt", ["lark", "gbnf"])
@pytest.mark.parametrize("name", ENGINES)
def test_every_program_the_engine_generates_checks_clean(name: str, fmt: str, scene: str) -> None:
    grammar = loaded(name, fmt, scene)
    worlds = Worlds()
    bad = []
    for seed in range(PROGRAMS):
        text = sample(grammar, seed)
        assert text is not None, f"seed {seed} did not finish"
        result = check_text(text, worlds=worlds, scene_path=_scene(scene))
        if not result.ok or result.diagnostics:
            bad.append((seed, text, [d.code for d in result.diagnostics]))
    assert not bad, bad[:3]


@pytest.mark.parametrize("fmt", ["lark", "gbnf"])
@pytest.mark.parametrize("name", ENGINES)
def test_the_engine_keeps_words_apart_and_comments_whole(name: str, fmt: str) -> None:
    grammar = loaded(name, fmt, "stove_moka")
    good = [
        "turn_on(stove_1)",
        # (llguidance's GBNF reader refuses blanks after a place or stack: docs/planners.md, known limits)
        "# the plan\n\n  scene stove_moka\nturn_on(stove_1) # on\n-> pick(moka_pot)->place(moka_pot,stove)",
        "goal turned_on(stove_1)\nturn_on(stove_1)",
    ]
    for text in good:
        assert accepts(grammar, text), text
        assert check_text(text, scene_path=_scene("stove_moka")).ok
    for text in (
        "scenestove_moka\nturn_on(stove_1)",  # a header word run into its name
        "goalturned_on(stove_1)\nturn_on(stove_1)",
        "turn_on(stove_1 #)\n",  # a comment that ends before its newline
        "turn_on(stove_1)->pick(moka_pot)->place(moka_pot,stove)#done",  # lilo reads this one; no newline
    ):
        assert not accepts(grammar, text), text
