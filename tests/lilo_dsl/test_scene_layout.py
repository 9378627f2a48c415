"""Scenes from users: what the simulator cannot build is refused by the scene loader, at the YAML key.

Each case writes a small manifest with one thing wrong and checks that ``lilo check --scene`` reports an
E002 at the line of the offending key (exit 1). The shipped scenes load clean. Distractors that seeds
0..PROBE_SEEDS-1 cannot all place are a W002 warning at ``distractors.count``.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from lilo_dsl.check import check_text
from lilo_dsl.cli import main
from lilo_dsl.layout import PROBE_SEEDS, PlacementError, sample_placements
from lilo_dsl.scene import Scene, load_scene
from lilo_dsl.yamlio import ConfigError, load_yaml

ROOT = Path(__file__).resolve().parents[2]
PROGRAM = "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)\n"

BASE = """\
scene: user
objects:
  alphabet_soup_1: {category: alphabet_soup, kinds: [graspable]}
  basket_1: {category: basket, kinds: [container]}
layout:
  regions:
    soup: {centre_m: [0.05, -0.10], half_m: [0.02, 0.02]}
    basket: {centre_m: [0.0, 0.26], half_m: [0.01, 0.01]}
    free: {centre_m: [0.15, 0.0]}
  place:
    alphabet_soup_1: soup
    basket_1: basket
  distractors: {count: [0, 1], categories: [milk], regions: [free]}
"""


def _line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


def _check(tmp_path: Path, text: str) -> list[tuple[int, str]]:
    path = tmp_path / "user.yaml"
    path.write_text(text, encoding="utf-8")
    result = check_text(PROGRAM, scene_path=path)
    assert all(d.file == str(path) for d in result.diagnostics)
    return [(d.line, d.message) for d in result.diagnostics if d.code == "E002"]


def test_the_base_scene_is_clean(tmp_path: Path) -> None:
    assert _check(tmp_path, BASE) == []


CASES = {
    "impossible layout": (
        ("basket_1: basket", "basket_1: soup"),
        "basket_1: soup",
        "no free spot for `basket_1` in region `soup`",
    ),
    "category without a model": (
        ("category: basket,", "category: hamper,"),
        "category: hamper",
        "no model of category `hamper`",
    ),
    "kind the model cannot be": (
        ("category: basket, kinds: [container]", "category: basket, kinds: [container, switch]"),
        "basket_1:",
        "a basket in the simulator cannot be switch",
    ),
    "NaN coordinate": (
        ("[0.05, -0.10], half_m", "[.nan, -0.10], half_m"),
        ".nan",
        "finite number",
    ),
    "infinite coordinate": (
        ("centre_m: [0.15, 0.0]", "centre_m: [0.15, -.inf]"),
        "-.inf",
        "finite number",
    ),
    "absurd distractor count": (
        ("count: [0, 1]", "count: [0, 100000]"),
        "distractors:",
        "100000 distractors: at most",
    ),
    "negative distractor count": (("count: [0, 1]", "count: [3, 1]"), "distractors:", "count[0] <= count[1]"),
    "distractor that is a fixture": (("categories: [milk]", "categories: [stove]"), "categories", "fixture"),
    "region off the table": (
        ("centre_m: [0.15, 0.0]}", "centre_m: [0.15, 0.70]}"),
        "free:",
        "is not on the table",
    ),
    "region out of reach": (
        ("[0.05, -0.10], half_m", "[0.40, -0.10], half_m"),
        "soup:",
        "out of reach",
    ),
    "region under the robot": (
        ("[0.05, -0.10], half_m", "[-0.33, 0.0], half_m"),
        "soup:",
        "out of reach",
    ),
    "unknown region": (("basket_1: basket", "basket_1: nowhere"), "basket_1: nowhere", "unknown region"),
    "object without a region": (("    basket_1: basket\n", ""), "place:", "`basket_1` has no region"),
}


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
def test_bad_scene_is_located(case: str, tmp_path: Path) -> None:
    (old, new), key, message = CASES[case]
    assert old in BASE
    text = BASE.replace(old, new, 1)
    problems = _check(tmp_path, text)
    assert problems, f"{case}: no E002"
    line = _line_of(text, key)
    assert any(msg_line == line and message in msg for msg_line, msg in problems), (line, problems)


def test_check_cli_exits_1_at_the_yaml_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = tmp_path / "user.yaml"
    scene.write_text(BASE.replace("basket_1: basket", "basket_1: soup"), encoding="utf-8")
    program = tmp_path / "p.lilo"
    program.write_text(PROGRAM, encoding="utf-8")
    assert main(["check", str(program), "--scene", str(scene)]) == 1
    err = capsys.readouterr().err
    assert f"{scene}:12:" in err and "E002" in err and "Traceback" not in err


def test_a_scene_without_a_layout_is_not_a_simulator_scene_and_checks() -> None:
    scene = load_scene(ROOT / "tasks" / "real" / "scenes" / "real_table.yaml")
    assert scene.layout is None


@pytest.mark.parametrize("path", sorted((ROOT / "tasks" / "scenes").glob("*.yaml")), ids=lambda p: p.stem)
def test_shipped_scenes_place_for_many_seeds(path: Path) -> None:
    scene = load_scene(path)
    assert scene.layout is not None
    for seed in range(PROBE_SEEDS, PROBE_SEEDS + 40):
        sample_placements(scene.scene, scene.objects, scene.layout, seed)


def test_a_tight_layout_fails_for_some_seeds_with_the_object_named() -> None:
    """Placement is seeded: a region that only just holds two objects fails for some seeds, and the
    error names the object that did not fit (the simulator locates it at that object's key)."""
    text = BASE.replace(
        "soup: {centre_m: [0.05, -0.10], half_m: [0.02, 0.02]}",
        "soup: {centre_m: [0.05, -0.10], half_m: [0.045, 0.02]}",
    ).replace("basket_1: basket", "basket_1: basket\n    tomato_sauce_1: soup")
    text = text.replace(
        "  basket_1: {category: basket",
        "  tomato_sauce_1: {category: tomato_sauce, kinds: [graspable]}\n  basket_1: {category: basket",
    )
    doc = load_yaml(text, "tight.yaml")
    scene = Scene.model_validate(doc.data)
    assert scene.layout is not None
    failed = []
    for seed in range(300):
        try:
            sample_placements(scene.scene, scene.objects, scene.layout, seed)
        except PlacementError as e:
            failed.append(e.name)
    assert 0 < len(failed) < 300
    assert set(failed) == {"tomato_sauce_1"}


def test_config_error_lists_every_problem(tmp_path: Path) -> None:
    path = tmp_path / "two.yaml"
    path.write_text(
        BASE.replace("category: basket,", "category: hamper,").replace("count: [0, 1]", "count: [0, 99]"),
        encoding="utf-8",
    )
    with pytest.raises(ConfigError) as e:
        load_scene(path)
    assert len(e.value.problems) == 2


DISTRACTORS = "distractors: {count: [0, 1], categories: [milk], regions: [free]}"
FREE = "free: {centre_m: [0.15, 0.0]}"


def _distractor_scene(count: str, half_m: float) -> str:
    """BASE with ``count`` milk cartons asked for in the region ``free``, ``half_m`` each way."""
    assert DISTRACTORS in BASE and FREE in BASE
    text = BASE.replace(DISTRACTORS, f"distractors: {{count: {count}, categories: [milk], regions: [free]}}")
    return text.replace(FREE, f"free: {{centre_m: [0.15, 0.0], half_m: [{half_m}, {half_m}]}}")


def _short_seeds(text: str) -> list[int]:
    """The seeds of 0..PROBE_SEEDS-1 whose layout places fewer distractors than ``count``'s low end,
    counted from the placements themselves."""
    scene = Scene.model_validate(load_yaml(text, "user.yaml").data)
    assert scene.layout is not None
    lo = scene.layout.distractors.count[0]
    return [
        seed
        for seed in range(PROBE_SEEDS)
        if sum(
            p.name.startswith("distractor_")
            for p in sample_placements("user", scene.objects, scene.layout, seed)
        )
        < lo
    ]


def _w002(tmp_path: Path, text: str) -> list[tuple[int, str]]:
    path = tmp_path / "user.yaml"
    path.write_text(text, encoding="utf-8")
    result = check_text(PROGRAM, scene_path=path)
    assert result.ok and result.plan is not None, "a warning: the program still checks"
    assert all(d.code == "W002" and d.severity == "warning" for d in result.diagnostics)
    return [(d.line, d.message) for d in result.diagnostics]


@pytest.mark.parametrize(
    ("count", "half_m"),
    [("[2, 2]", 0.01), ("[2, 3]", 0.0), ("[2, 2]", 0.05), ("[3, 3]", 0.06)],
    ids=["two where one fits", "two on one point", "two, some seeds", "three, some seeds"],
)
def test_distractors_a_layout_cannot_hold_are_a_warning_at_their_count(
    count: str, half_m: float, tmp_path: Path
) -> None:
    text = _distractor_scene(count, half_m)
    short = _short_seeds(text)
    assert short, "the layout overfills"
    ((line, message),) = _w002(tmp_path, text)
    assert line == _line_of(text, "distractors:")
    assert f"low end {count.strip('[]').split(',')[0]}" in message
    if len(short) == PROBE_SEEDS:
        assert f"every one of seeds 0-{PROBE_SEEDS - 1}" in message
    else:
        assert f"{len(short)} of seeds 0-{PROBE_SEEDS - 1} ({', '.join(map(str, short))};" in message


@pytest.mark.parametrize(
    ("count", "half_m"), [("[0, 1]", 0.025), ("[1, 2]", 0.025), ("[2, 2]", 0.08), ("[3, 3]", 0.08)]
)
def test_distractors_a_layout_holds_have_no_warning(count: str, half_m: float, tmp_path: Path) -> None:
    text = _distractor_scene(count, half_m)
    assert _short_seeds(text) == []
    assert _w002(tmp_path, text) == []


def test_the_shipped_scenes_hold_their_distractors() -> None:
    for path in sorted((ROOT / "tasks" / "scenes").glob("*.yaml")):
        assert load_scene(path).warnings == (), path.stem
