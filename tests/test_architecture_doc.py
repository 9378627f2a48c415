"""The picture at the top of docs/architecture.md is drawn from the code and kept up to date."""

from __future__ import annotations

import importlib.util
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def generator() -> ModuleType:
    spec = importlib.util.spec_from_file_location("draw_architecture", ROOT / "docs" / "draw_architecture.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while the class is built
    spec.loader.exec_module(module)
    return module


def _labels(svg: Path) -> set[str]:
    texts = ET.parse(svg).getroot().iter("{http://www.w3.org/2000/svg}text")
    return {"".join(t.itertext()).strip() for t in texts}


@pytest.fixture(scope="module")
def model(generator: ModuleType) -> Any:
    return generator.build_model()


def _expected_labels(model: Any) -> set[str]:
    layers = {name for _, rows in model.layers for row in rows for name in row}
    protocols = model.protocols
    stages = {s.output for s in model.flow}
    return layers | stages | {p.name for p in protocols} | {i for p in protocols for i in p.implementations}


def test_the_committed_text_diagram_is_up_to_date(generator: ModuleType, model: Any) -> None:
    doc = generator.DOC.read_text(encoding="utf-8")
    assert generator.replace_block(doc, generator.text_diagram(model)) == doc, (
        "docs/architecture.md is stale: run python docs/draw_architecture.py"
    )


def test_the_model_reads_the_layers_flow_and_protocols_from_the_code(model: Any) -> None:
    runtime = dict(model.layers)["runtime"]
    assert {"cli", "cli_bench", "cli_serve"} <= set(runtime[0])
    assert [s.output for s in model.flow] == ["Program", "Plan", "Trace"]
    by_name = {p.name: p.implementations for p in model.protocols}
    assert "runtime.embodied.adapter.SimWorldAdapter" in by_name["World"]
    assert "runtime.symbolic.world.SymbolicWorld" in by_name["World"]
    assert "runtime.interaction.scripted.ScriptedPolicy" in by_name["SkillPolicy"]
    # The language's rows: a module sits above every lilo_dsl module it imports.
    rows = dict(model.layers)["lilo_dsl"]
    row_of = {name: i for i, row in enumerate(rows) for name in row}
    assert row_of["cli"] < row_of["planner"] < row_of["check"] < row_of["parser"] < row_of["lalr"]


def test_the_svg_is_drawn_and_the_committed_one_shows_the_current_model(
    generator: ModuleType, model: Any, tmp_path: Path
) -> None:
    out = tmp_path / "architecture.svg"
    generator.draw_svg(model, out)
    expected = _expected_labels(model)
    assert expected <= _labels(out)
    missing = expected - _labels(ROOT / "docs" / "architecture.svg")
    assert not missing, f"docs/architecture.svg is stale (run python docs/draw_architecture.py): {missing}"
