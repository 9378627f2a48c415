"""The corpus: every program under tasks/ checks clean, is formatted, and follows BENCHMARK.md.

The step sequences below are BENCHMARK.md's tables (the specification, not the programs' output);
each step of a program is matched to its benchmark skill id through the library's ``catalogue``.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from lilo_dsl import ast
from lilo_dsl.check import CheckResult, check_file, check_text
from lilo_dsl.fmt import format_text
from lilo_dsl.plan import PlanStep
from lilo_dsl.skills import SkillLibrary
from lilo_dsl.worlds import Worlds

ROOT = Path(__file__).resolve().parents[2]
TASKS = ROOT / "tasks"
SIM = sorted(TASKS.glob("*.lilo"))
REAL = sorted((TASKS / "real").glob("*.lilo"))
EXAMPLES = sorted((ROOT / "docs" / "scenes" / "example").glob("*.lilo"))
"""Programs over the documented example scenes (docs/scenes/README.md), found beside them."""
WORLDS = Worlds()

SIM_SEQUENCES = {
    1: "S14 S12 S13",
    2: "S12 S13 S14",
    3: "S1 S2 S3 S4",
    4: "S3 S4 S1 S2",
    5: "S1 S2 S5 S6",
    6: "S5 S6 S1 S2",
    7: "S3 S4 S15 S16",
    8: "S15 S16 S3 S4",
    9: "S19 S20 S21 S22",
    10: "S21 S22 S19 S20",
    11: "S19 S20 S17 S18",
    12: "S17 S18 S19 S20",
    13: "S7 S8 S7 S8 S7 S9 S3 S4 S11",
    14: "S3 S4 S7 S8 S7 S9 S7 S8 S11",
    15: "S7 S8 S7 S9 S3 S4 S7 S8 S11",
    16: "S14 S12 S13 S14 S12 S13 S7 S8 S7 S8",
    17: "S7 S8 S7 S8 S14 S12 S13 S14 S12 S13",
    18: "S7 S8 S14 S12 S13 S7 S8 S14 S12 S13",
    19: "S5 S6 S5 S6 S1 S2 S1 S2 S3 S4 S3 S4 S7 S10 S7 S8",
    20: "S1 S2 S5 S6 S1 S2 S5 S6 S3 S4 S3 S4 S7 S10 S7 S8",
    21: "S1 S2 S1 S2 S5 S6 S5 S6 S3 S4 S3 S4 S7 S10 S7 S8",
}
REAL_SEQUENCES = {
    1: ("standard", "S1 S2 S3 S4"),
    2: ("standard", "S3 S4 S5 S6"),
    3: ("standard", "S7 S8 S5 S6 S3 S4 S1 S2"),
    4: ("clutter", "S1 S2 S3 S4"),
    5: ("clutter", "S3 S4 S5 S6"),
    6: ("permuted", "S3 S4 S1 S2"),
    7: ("permuted", "S5 S6 S3 S4"),
    8: ("permuted", "S3 S4 S1 S2 S7 S8 S5 S6"),
}
SIM_TITLE = re.compile(r"# T(\d+): (.+) \((\d+) steps\)")
REAL_TITLE = re.compile(r"# Real-world task (\d), (standard|clutter|permuted): (.+) \((\d+) steps\)")


def _check(path: Path) -> CheckResult:
    return check_file(path, worlds=WORLDS)


def _signature(step: PlanStep) -> tuple[str, tuple[str | None, ...], object]:
    """What identifies a benchmark skill: the skill, its objects' categories, its relation."""
    return step.skill, step.categories, step.params.get("relation")


def _catalogue(library: SkillLibrary, scenes: Path) -> dict[tuple[str, tuple[str | None, ...], object], str]:
    """Benchmark skill id by signature, from each catalogue entry checked in its own scene."""
    ids = {}
    for sid, entry in library.catalogue.items():
        text = f"scene {entry.scene}\nskills {library.library}\n\n"
        text += f"{entry.setup} -> {entry.call}" if entry.setup else entry.call
        result = check_text(text, f"<{sid}>", worlds=WORLDS, base_dir=scenes.parent)
        assert result.plan is not None, (sid, [d.message for d in result.diagnostics])
        signature = _signature(result.plan.steps[-1])
        assert signature not in ids, f"{sid} and {ids.get(signature)} are the same call"
        ids[signature] = sid
    return ids


def _sequence(result: CheckResult, catalogue: dict[tuple[str, tuple[str | None, ...], object], str]) -> str:
    assert result.plan is not None
    return " ".join(catalogue.get(_signature(s), f"?{s.text}") for s in result.plan.steps)


@pytest.mark.parametrize("path", SIM + REAL, ids=lambda p: str(p.relative_to(TASKS)))
def test_program_checks_clean_and_is_formatted(path: Path) -> None:
    result = _check(path)
    assert result.diagnostics == []
    assert result.plan is not None and result.program is not None
    for header in ("task", "scene", "goal"):
        assert result.program.header(header) is not None, f"{path.name} has no `{header}` header"
    text = path.read_text(encoding="utf-8")
    assert format_text(text, str(path)) == text, f"run `lilo fmt --write {path}`"


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_program_checks_clean_against_its_own_scene(path: Path) -> None:
    result = _check(path)
    assert result.diagnostics == [] and result.scene is not None and result.plan is not None
    assert result.scene.layout is not None, "an example scene is a simulator scene"
    assert Path(result.scene.where(("scene",))[0]).parent == path.parent / "scenes"
    text = path.read_text(encoding="utf-8")
    assert format_text(text, str(path)) == text, f"run `lilo fmt --write {path}`"


def test_the_21_simulation_tasks_follow_the_benchmark() -> None:
    library = _check(TASKS / "table_org.lilo").library
    assert library is not None
    catalogue = _catalogue(library, TASKS / "scenes")
    manifest = yaml.safe_load((TASKS / "benchmark.yaml").read_text(encoding="utf-8"))["tasks"]
    seen = set()
    for path in SIM:
        m = SIM_TITLE.fullmatch(path.read_text(encoding="utf-8").splitlines()[0])
        assert m is not None, f"{path.name}: first line is not `# T<n>: <title> (<k> steps)`"
        number, steps = int(m.group(1)), int(m.group(3))
        result = _check(path)
        assert result.plan is not None
        assert len(result.plan.steps) == steps
        assert _sequence(result, catalogue) == SIM_SEQUENCES[number], path.name
        assert manifest[f"T{number}"]["file"] == path.name
        seen.add(number)
    assert seen == set(SIM_SEQUENCES)
    assert (TASKS / "table_org.lilo").read_text(encoding="utf-8").startswith("# T19:")


def test_the_8_real_world_tasks_follow_the_benchmark() -> None:
    library = _check(REAL[0]).library
    assert library is not None and library.library == "real"
    catalogue = _catalogue(library, TASKS / "real" / "scenes")
    seen = set()
    for path in REAL:
        m = REAL_TITLE.fullmatch(path.read_text(encoding="utf-8").splitlines()[0])
        assert m is not None, (
            f"{path.name}: first line is not `# Real-world task <n>, <type>: <title> (<k> steps)`"
        )
        number, kind, steps = int(m.group(1)), m.group(2), int(m.group(4))
        result = _check(path)
        assert result.plan is not None and result.program is not None
        assert result.program.header("skills").name.name == "real"
        assert len(result.plan.steps) == steps
        assert (kind, _sequence(result, catalogue)) == REAL_SEQUENCES[number], path.name
        assert result.scene is not None
        assert (result.scene.scene == "real_clutter") == (kind == "clutter")
        seen.add(number)
    assert seen == set(REAL_SEQUENCES)


def _atoms(cond: ast.Cond) -> set[tuple[str, tuple[str, ...]]]:
    if isinstance(cond, ast.Atom):
        return {(cond.predicate.name, tuple(a.name for a in cond.args))}
    assert isinstance(cond, ast.And), "benchmark goals are conjunctions"
    return set().union(*(_atoms(c) for c in cond.operands))


@pytest.mark.parametrize("path", SIM + REAL, ids=lambda p: str(p.relative_to(TASKS)))
def test_goal_is_what_the_steps_achieve(path: Path) -> None:
    """The goal is the conjunction of the effects the steps leave behind: each place's relation
    (unless a later step moves the object again), each switch turned on, each drawer closed."""
    result = _check(path)
    assert result.plan is not None and result.plan.goal is not None
    effects: dict[str, tuple[str, tuple[str, ...]]] = {}
    for step in result.plan.steps:
        if step.skill == "pick":
            continue
        (check,) = step.success
        effects[check.args[0]] = (check.predicate, check.args)
    assert _atoms(result.plan.goal) == set(effects.values())
