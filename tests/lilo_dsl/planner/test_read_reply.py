"""Reading planner replies: no silent change (every dropped call and every rewrite is located in the
reply), the separators people write, JSON replies, Python-style calls, synonyms, names and values."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from lilo_dsl.check import check_text
from lilo_dsl.parser import parse
from lilo_dsl.planner.extract import extract
from lilo_dsl.planner.read import read_reply
from lilo_dsl.scene import load_scene
from lilo_dsl.skills import load_library
from lilo_dsl.worlds import Worlds

ROOT = Path(__file__).resolve().parents[3]
SCENES = ROOT / "tasks" / "scenes"
LIBERO = load_library(ROOT / "skills" / "libero.yaml")


def read(reply: str, scene: str) -> tuple[str, list[str], object]:
    result = read_reply(reply, scene=load_scene(SCENES / f"{scene}.yaml"), library=LIBERO)
    assert result.ok, (result.text, result.diagnostics)
    return result.text, [c.fix for c in result.changes], result


def same(a: str, b: str) -> bool:
    pa, pb = parse(a).program, parse(b).program
    return pa is not None and pb is not None and pa.chain == pb.chain


@pytest.mark.parametrize(
    ("reply", "want"),
    [
        ("turn_on(stove_1) => pick(moka_pot_1) => place(moka_pot_1, stove_1)", 3),
        ("pick(moka_pot_1); place(moka_pot_1, stove_1); turn_on(stove_1)", 3),
        ("pick(moka_pot_1)\nplace(moka_pot_1, stove_1)\nturn_on(stove_1)\n", 3),
        ("1. pick(moka_pot_1)\n2. place(moka_pot_1, stove_1)\n3. turn_on(stove_1)", 3),
        ("Step 1: pick(moka_pot_1)\nStep 2: place(moka_pot_1, stove_1)\nStep 3: turn_on(stove_1)", 3),
        ("pick(moka_pot_1) → place(moka_pot_1, stove_1) → turn_on(stove_1)", 3),
        ("First pick(moka_pot_1), then place(moka_pot_1, stove_1), finally turn_on(stove_1).", 3),
    ],
)
def test_separators_people_write_are_the_chain_they_mean(reply: str, want: int) -> None:
    text, fixes, _ = read(reply, "stove_moka")
    program = parse(text).program
    assert program is not None and len(program.calls()) == want
    assert "separator" in fixes or "->" in reply


def test_a_numbered_list_is_not_read_as_numbers() -> None:
    text, _, _ = read("1. pick(moka_pot_1)\n2. place(moka_pot_1, stove_1)", "stove_moka")
    assert same(text, "pick(moka_pot_1) -> place(moka_pot_1, stove_1)")


def test_options_are_kept_through_a_trailing_comma() -> None:
    reply = (
        "Step 1: pick(black_bowl_1)\nStep 2: place(black_bowl_1, plate_1)\n"
        "Step 3: close(bottom_drawer) [retries=5,]"
    )
    text, fixes, _ = read(reply, "kitchen_org")
    want = "pick(black_bowl_1) -> place(black_bowl_1, plate_1) -> close(bottom_drawer) [retries=5]"
    assert same(text, want) and "trailing-comma" in fixes


def test_calls_left_out_are_warnings_located_in_the_reply() -> None:
    reply = (
        "I thought of open(bottom_drawer) first. The plan:\n\n"
        "pick(black_bowl_1) -> place(black_bowl_1, plate_1)"
    )
    result = read_reply(reply, scene=SCENES / "kitchen_org.yaml")
    assert result.ok
    (left,) = result.left_out
    assert left.code == "P001" and left.severity == "warning"
    assert reply.split("\n")[left.line - 1][left.column - 1 :].startswith("open(bottom_drawer)")


def test_every_rewrite_is_located_in_the_reply() -> None:
    reply = "1. grab('black_bowl_1')\n2. put('black_bowl_1', 'plate_1'); shut(bottom_drawer) [retries=three]"
    text, fixes, result = read(reply, "kitchen_org")
    assert same(
        text, "pick(black_bowl_1) -> place(black_bowl_1, plate_1) -> close(bottom_drawer) [retries=3]"
    )
    assert {"separator", "quoted-name", "skill-alias", "word-number"} <= set(fixes)
    for c in result.changes:  # type: ignore[attr-defined]
        assert c.reply_start is not None and c.reply_end is not None
    spans = {c.fix: reply[c.reply_start : c.reply_end] for c in result.changes}  # type: ignore[attr-defined]
    assert spans["skill-alias"] in ("grab", "put", "shut")
    assert spans["word-number"] == "three"


@pytest.mark.parametrize(
    "reply",
    [
        '["pick(butter_1)", "place(butter_1, basket_1)"]',
        '[{"skill": "pick", "args": ["butter_1"]}, {"skill": "place", "args": ["butter_1", "basket_1"]}]',
        '{"plan": [{"action": "pick", "arguments": {"obj": "butter_1"}},'
        ' {"action": "place", "arguments": {"target": "basket_1", "obj": "butter_1"}}]}',
        '```json\n{"steps": [{"skill": "pick", "objects": ["butter_1"]},'
        ' {"skill": "place", "objects": ["butter_1", "basket_1"]}]}\n```',
    ],
)
def test_json_replies(reply: str) -> None:
    text, fixes, _ = read(reply, "cheese_butter")
    assert same(text, "pick(butter_1) -> place(butter_1, basket_1)")
    assert "json" in fixes


def test_the_flat_schema_reply_round_trips() -> None:
    from lilo_dsl.planner.flat import to_json_text

    source = (ROOT / "tasks" / "kitchen_org.lilo").read_text(encoding="utf-8")
    data, _ = to_json_text(source)
    assert data is not None
    text, _, _ = read(data, "kitchen_org")
    assert same(text, source)


def test_a_json_key_that_is_not_read_is_a_warning() -> None:
    reply = '[{"skill": "pick", "args": ["butter_1"], "speed": "fast"}, "place(butter_1, basket_1)"]'
    result = read_reply(reply, scene=SCENES / "cheese_butter.yaml")
    assert result.ok and [d.code for d in result.left_out] == ["P001"]
    assert "speed" in result.left_out[0].message


@pytest.mark.parametrize(
    ("reply", "fix"),
    [
        ('```python\npick("moka_pot_1")\nplace("moka_pot_1", "stove_1")\n```', "quoted-name"),
        ("pick(obj=moka_pot_1) -> place(target=stove_1, obj=moka_pot_1)", "keyword-by-name"),
        ("pick(moka_pot_1,) -> place(moka_pot_1, stove_1,)", "trailing-comma"),
        ("PICK(moka_pot_1) -> Place(moka_pot_1, stove_1)", "skill-case"),
        ("grab(moka_pot_1) -> put(moka_pot_1, stove_1)", "skill-alias"),
        ("pick(Moka_Pot_1) -> place(Moka_Pot_1, stove_1)", "object-case"),
        ("pick(pot) -> place(pot, stove_1)", "object-word"),
    ],
)
def test_what_planners_write_is_repaired_by_a_named_fix(reply: str, fix: str) -> None:
    text, fixes, _ = read(reply, "stove_moka")
    assert same(text, "pick(moka_pot_1) -> place(moka_pot_1, stove_1)")
    assert fix in fixes


@pytest.mark.parametrize(
    ("option", "fixed", "fix"),
    [
        ("retries=three", "retries=3", "word-number"),
        ('retries="3"', "retries=3", "string-number"),
        ("timeout=10", "timeout=10s", "time-unit"),
        ('timeout="10s"', "timeout=10s", "string-value"),
        ('on_fail="skip"', "on_fail=skip", "string-value"),
    ],
)
def test_values_are_retyped(option: str, fixed: str, fix: str) -> None:
    text, fixes, _ = read(f"turn_on(stove_1) [{option}]", "stove_moka")
    assert same(text, f"turn_on(stove_1) [{fixed}]") and fix in fixes


def test_choice_values_and_labels() -> None:
    text, _, _ = read('pick(pudding) -> place(pudding, plate, relation="right_of")', "mug_pudding")
    assert same(text, "pick(chocolate_pudding_1) -> place(chocolate_pudding_1, plate, relation=right_of)")
    text, fixes, _ = read('pick(white_mug_1) -> place(white_mug_1, "left plate")', "two_mugs")
    assert same(text, "pick(white_mug_1) -> place(white_mug_1, plate_1)") and "object-label" in fixes


def test_nothing_is_guessed_between_equals() -> None:
    result = read_reply("pick(bowl) -> place(bowl, plate_1)", scene=SCENES / "kitchen_org.yaml")
    assert not result.ok
    result = read_reply("pick(mug) -> place(mug, plate_1)", scene=SCENES / "two_mugs.yaml")
    assert not result.ok


def test_a_reply_without_a_program() -> None:
    result = read_reply("I cannot do this task.")
    assert not result.ok and result.diagnostics[0].code == "P003"


def test_a_clean_fenced_program_is_taken_as_written() -> None:
    source = (ROOT / "tasks" / "kitchen_org.lilo").read_text(encoding="utf-8")
    found = extract(f"Here:\n```lilo\n{source}```\n")
    assert found is not None and found.text == source and not found.changes


def test_aliases_are_unique_in_a_library(tmp_path: Path) -> None:
    from lilo_dsl.yamlio import ConfigError

    text = (ROOT / "skills" / "libero.yaml").read_text(encoding="utf-8")
    bad = tmp_path / "lib.yaml"
    bad.write_text(text.replace("aliases: [switch_on", "aliases: [grab, switch_on"), encoding="utf-8")
    with pytest.raises(ConfigError):
        load_library(bad)
    worlds = Worlds()
    assert not check_text("grab(butter_1)", worlds=worlds, scene_path=SCENES / "cheese_butter.yaml").ok


def test_bench_repair_on_the_reply_corpus_meets_its_targets() -> None:
    out = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "bench_repair.py"), "--replies", "--json"],
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    ).stdout
    import json

    figures = json.loads(out)
    assert figures["replies"] >= 60
    assert figures["clean_but_different"] == 0
    assert figures["intended"] >= 0.9 * figures["replies"]
