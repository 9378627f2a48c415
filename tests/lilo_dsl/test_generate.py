"""The random program generator: every program it emits checks clean, has 4-24 steps, is the same for the
same key, and over many seeds the programs use groups, alternatives, options and objects moved twice.

Generator seeds 1..99 are the development seeds (the benchmark reports on one drawn outside them)."""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from lilo_dsl.check import check_text
from lilo_dsl.generate import MAX_STEPS, MIN_STEPS, Generator
from lilo_dsl.parser import parse
from lilo_dsl.scene import load_scene
from lilo_dsl.skills import load_library
from lilo_dsl.worlds import Worlds

ROOT = Path(__file__).resolve().parents[2]
SCENES = sorted((ROOT / "tasks" / "scenes").glob("*.yaml"))
LIBRARY = load_library(ROOT / "skills" / "libero.yaml")
WORLDS = Worlds()


@cache
def generator(path: Path) -> Generator:
    return Generator(load_scene(path), LIBRARY, path)


@settings(max_examples=120, deadline=None)
@given(st.sampled_from(SCENES), st.integers(1, 99), st.integers(1, 200))
def test_every_generated_program_checks_clean(path: Path, seed: int, k: int) -> None:
    text = generator(path).program(f"{seed}:{k}")
    result = check_text(text, worlds=WORLDS, scene_path=path)
    assert result.diagnostics == [], text
    assert result.plan is not None and MIN_STEPS <= len(result.plan.steps) <= MAX_STEPS
    assert result.plan.goal is not None
    m = re.search(r"\((\d+) steps\)", text.splitlines()[0])
    assert m is not None and int(m.group(1)) == len(result.plan.steps)


def test_the_same_key_gives_the_same_program_and_keys_differ() -> None:
    path = ROOT / "tasks" / "scenes" / "kitchen_org.yaml"
    fresh = Generator(load_scene(path), LIBRARY, path)
    texts = [generator(path).program(f"5:{k}") for k in range(1, 11)]
    assert [fresh.program(f"5:{k}") for k in range(1, 11)] == texts
    assert len(set(texts)) == len(texts)


def _features(text: str) -> set[str]:
    program = parse(text).program
    assert program is not None and program.chain is not None
    out: set[str] = set()
    if "{" in text:
        out.add("group")
    if "|" in text:
        out.add("alternative")
    if re.search(r"\)\s*\[", text):
        out.add("option")
    picks = re.findall(r"pick\((\w+)\)", text)
    if len(picks) != len(set(picks)):
        out.add("moved twice")
    if "relation=" in text:
        out.add("relation")
    return out


def test_programs_cover_groups_alternatives_options_and_objects_moved_twice() -> None:
    seen: set[str] = set()
    lengths: set[int] = set()
    skills: set[str] = set()
    for path in SCENES:
        for k in range(1, 13):
            text = generator(path).program(f"11:{k}")
            seen |= _features(text)
            result = check_text(text, worlds=WORLDS, scene_path=path)
            assert result.plan is not None
            lengths.add(len(result.plan.steps))
            skills |= {s.skill for s in result.plan.steps}
    assert seen == {"group", "alternative", "option", "moved twice", "relation"}
    assert min(lengths) == MIN_STEPS and max(lengths) >= 18
    assert skills == set(LIBRARY.skills), "every skill of the library appears"
