"""Flat JSON schema and conversion, syntax fixes, repair, extraction and prompts."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest

from lilo_dsl.check import check_text
from lilo_dsl.cli import main
from lilo_dsl.parser import parse
from lilo_dsl.planner.extract import extract
from lilo_dsl.planner.flat import from_json_text, planner_schema, to_json_text
from lilo_dsl.planner.prompt import build_prompt
from lilo_dsl.planner.repair import repair
from lilo_dsl.scene import load_scene
from lilo_dsl.skills import load_library
from lilo_dsl.worlds import Worlds

ROOT = Path(__file__).resolve().parents[3]
TASKS = sorted((ROOT / "tasks").rglob("*.lilo"))
SCENE = ROOT / "tasks" / "scenes" / "kitchen_org.yaml"


def test_flat_schema_validates_every_task_and_round_trips() -> None:
    schema = planner_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    text = json.dumps(schema)
    assert "oneOf" not in text and "anyOf" not in text
    for path in TASKS:
        source = path.read_text(encoding="utf-8")
        data, diags = to_json_text(source)
        assert data is not None and not diags
        jsonschema.validate(json.loads(data), schema)
        assert parse(from_json_text(data)).program == parse(source).program, path


def test_specialised_schema_closes_the_vocabularies(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema", "--planner", "--scene", str(SCENE)]) == 0
    schema = json.loads(capsys.readouterr().out)
    data, _ = to_json_text((ROOT / "tasks" / "kitchen_org.lilo").read_text(encoding="utf-8"))
    assert data is not None
    jsonschema.validate(json.loads(data), schema)
    bad = json.loads(data)
    bad["steps"][0]["objects"] = ["black_bowl_9"]
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, schema)


def test_flat_round_trip_of_groups_alternatives_and_header_order() -> None:
    source = (
        "budget(attempts=20)\ntask t\ngoal not (on(a, b) or closed(c)) and open(d)\n"
        "pick(a) [retries=2, on_fail=skip] -> { place(a, b, relation=on) | place(a, c) } [retries=1]"
    )
    data, _ = to_json_text(source)
    assert data is not None
    assert parse(from_json_text(data)).program == parse(source).program


def test_syntax_errors_carry_one_safe_fix() -> None:
    cases = {
        "pick(x) -> place(x basket)": "pick(x) -> place(x, basket)",
        "pick(x -> place(x, b)": "pick(x) -> place(x, b)",
        "pick(x)) -> place(x, b)": "pick(x) -> place(x, b)",
        "place(x, b,)": "place(x, b)",
        "pick(x) => place(x, b)": "pick(x) -> place(x, b)",
    }
    for broken, fixed in cases.items():
        d = check_text(broken).diagnostics[0]
        assert d.code == "L001"
        (s,) = [s for s in d.suggestions if s.safe]
        e = s.edits[0]
        assert parse(broken[: e.start] + e.text + broken[e.end :]).program == parse(fixed).program


def test_repair_restores_the_meant_program() -> None:
    original = (ROOT / "tasks" / "kitchen_org.lilo").read_text(encoding="utf-8")
    broken = original.replace("place(black_bowl_1, plate_1)", "plcae(black_bowl_1 plate_1)").replace(
        "pick(cream_cheese_1)\n  -> ", ""
    )
    result = repair(broken, base_dir=ROOT / "tasks", worlds=Worlds())
    assert result.ok, result.diagnostics
    assert parse(result.text).program == parse(original).program
    assert {c.code for c in result.changes} == {"L001", "L101", "L301"}


def test_repair_leaves_what_is_ambiguous() -> None:
    result = repair(
        "pick(black_bowl) -> place(black_bowl, plate_1)",
        scene=load_scene(SCENE),
        library=load_library(ROOT / "skills" / "libero.yaml"),
    )
    assert not result.ok and not result.changes


def test_check_fix_rewrites_the_file(tmp_path: Path, capsys: object) -> None:
    f = tmp_path / "p.lilo"
    f.write_text("pick(black_bowl_1) -> place(black_bowl_1 plate_1)\n", encoding="utf-8")
    assert main(["check", "--fix", "--scene", str(SCENE), str(f)]) == 0
    assert f.read_text(encoding="utf-8") == "pick(black_bowl_1) -> place(black_bowl_1, plate_1)\n"


def test_extract_prefers_the_lilo_fence_then_the_longest_span() -> None:
    reply = "Plan:\n```lilo\npick(a) -> place(a, b)\n```\nor maybe pick(c)"
    assert extract(reply) is not None and extract(reply).text == "pick(a) -> place(a, b)\n"  # type: ignore[union-attr]
    prose = "First I pick it up: pick(a) -> place(a, b). Then done."
    found = extract(prose)
    assert found is not None and found.text == "pick(a) -> place(a, b)"
    assert extract("no program here.") is None
    noise = "We could pick(the) cup, or (maybe) place it; see step(3). " * 200
    found = extract(noise + "\nscene s\npick(a) -> place(a, b) -> turn_on(s)\n" + noise)
    assert found is not None and found.text == "scene s\npick(a) -> place(a, b) -> turn_on(s)"


def test_prompt_examples_check_and_come_from_other_scenes() -> None:
    text = build_prompt(
        "put the bowls on the plates", load_scene(SCENE), load_library(ROOT / "skills" / "libero.yaml")
    )
    blocks = text.split("```lilo\n")[1:]
    assert len(blocks) == 2
    for block in blocks:
        program = block.split("```")[0]
        assert "scene kitchen_org" not in program
        assert check_text(program, base_dir=ROOT / "tasks").ok
    assert "stack(obj: graspable, target: surface)" in text and "black_bowl_1: black_bowl" in text


def test_cli_grammar_convert_schema(tmp_path: Path) -> None:
    assert main(["grammar", "--format", "gbnf", "--scene", str(SCENE)]) == 0
    assert main(["grammar", "--scene", str(tmp_path / "missing.yaml")]) == 2
    broken = tmp_path / "broken.yaml"
    broken.write_text("scene: broken\nobjects: {basket_1: {category: basket, kind: container}}\n")
    assert main(["grammar", "--scene", str(broken)]) == 1  # E002, as `lilo check` exits
    assert main(["schema", "--planner"]) == 0
    bad = tmp_path / "bad.json"
    bad.write_text('{"steps": 3}', encoding="utf-8")
    assert main(["convert", str(bad), "--to", "lilo"]) == 1


def test_prompt_examples_are_sentences_of_their_scenes_grammar() -> None:
    pytest.importorskip("llguidance")
    from lilo_dsl.planner.emit import to_lark
    from lilo_dsl.planner.engines import Llguidance, accepts
    from lilo_dsl.planner.specialise import specialise

    library = load_library(ROOT / "skills" / "libero.yaml")
    text = build_prompt(
        "put the white mug on the left plate", load_scene(ROOT / "tasks/scenes/two_mugs.yaml"), library
    )
    blocks = [b.split("```")[0] for b in text.split("```lilo\n")[1:]]
    assert blocks and all("task " not in b for b in blocks)
    for block in blocks:
        program = parse(block).program
        assert program is not None
        scene = load_scene(ROOT / "tasks" / "scenes" / f"{program.header('scene').name.name}.yaml")
        assert accepts(Llguidance("lark", to_lark(specialise(library, scene))), block), block


def test_prompt_lists_labels_and_place_names() -> None:
    library = load_library(ROOT / "skills" / "libero.yaml")
    text = build_prompt("x", load_scene(ROOT / "tasks/scenes/two_mugs.yaml"), library)
    assert '- plate_1: plate; surface; "left plate"; at x=0.00 m, y=-0.30 m' in text
    text = build_prompt("x", load_scene(ROOT / "tasks/scenes/cooking_prep.yaml"), library)
    assert '"left moka pot"' in text and '"right moka pot"' in text


@pytest.mark.parametrize(
    "bad",
    [
        "place(chocolate_pudding_1, plate_1, relation=onto)",  # not a choice
        "pick(plate_1)",  # a plate is not graspable
        "pick(chocolate_pudding_1) [retries=three]",  # not digits
        "pick(chocolate_pudding_1, plate_1)",  # arity
        "pick(chocolate_pudding_1) [speed=2]",  # no such option
        "place(chocolate_pudding_1, plate_1, height=2)",  # no such parameter
    ],
)
def test_specialised_schema_types_parameters_and_options(
    bad: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["schema", "--planner", "--scene", str(ROOT / "tasks/scenes/mug_pudding.yaml")]) == 0
    schema = json.loads(capsys.readouterr().out)
    jsonschema.Draft202012Validator.check_schema(schema)
    good, _ = to_json_text((ROOT / "tasks" / "mug_pudding.lilo").read_text(encoding="utf-8"))
    assert good is not None
    jsonschema.validate(json.loads(good), schema)
    data, _ = to_json_text(bad)
    assert data is not None
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(json.loads(data), schema)
