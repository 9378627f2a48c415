"""The zero-shot program benchmark of ``lilo bench --generated N``: N random programs that check clean
(:mod:`lilo_dsl.generate`), written as files so each one replays with ``lilo run``, then run by the
bench machinery and summarised as task success (every step and the goal), SR and AP."""

from __future__ import annotations

import shutil
from collections import defaultdict
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from lilo_dsl.generate import GenerationError, Generator
from lilo_dsl.resources import resource_dir
from lilo_dsl.scene import Scene, load_scene
from lilo_dsl.skills import SkillLibrary, load_library
from lilo_dsl.worlds import shipped_library
from lilo_dsl.yamlio import ConfigError


class GeneratedError(Exception):
    """A scene cannot be generated over, or the programs folder holds other programs."""


def shipped_sim_scenes() -> list[Path]:
    """The shipped scene manifests the simulator can build (those with a ``layout:``), by name."""
    paths = sorted((resource_dir("tasks") / "scenes").glob("*.yaml"))
    return [p for p in paths if load_scene(p).layout is not None]


def resolve_scene(name: str) -> Path:
    """``--scene`` for generated programs: a manifest path, or the name of a shipped scene."""
    path = Path(name)
    if path.suffix in (".yaml", ".yml") or path.is_file():
        return path
    return resource_dir("tasks") / "scenes" / f"{name}.yaml"


def write_programs(n: int, seed: int, scenes: Sequence[Path], out: Path) -> list[tuple[str, Path]]:
    """Generate programs ``G1``…``Gn`` (program k over ``scenes[k % len(scenes)]``) into ``out``.

    Each program goes to ``out/G<k>_<scene>.lilo`` and its scene to ``out/scenes/<scene>.yaml``, where
    the program's ``scene`` header finds it. A file already there must be the same (a resumed run).

    Raises:
        GeneratedError: a scene does not load, leaves nothing to generate, or a file differs.
    """
    library: SkillLibrary = load_library(shipped_library("libero"))
    loaded: list[tuple[Scene, Path]] = []
    for path in scenes:
        try:
            scene = load_scene(path)
        except ConfigError as e:
            raise GeneratedError(str(e)) from None
        if scene.layout is None:
            raise GeneratedError(
                f"{path}: scene `{scene.scene}` has no `layout:`; the simulator cannot build it"
            )
        loaded.append((scene, path))
    (out / "scenes").mkdir(parents=True, exist_ok=True)
    generators: dict[str, Generator] = {}
    for scene, path in loaded:
        copy = out / "scenes" / f"{scene.scene}.yaml"
        if copy.exists() and copy.read_bytes() != path.read_bytes():
            raise GeneratedError(f"{copy} differs from {path}: use another --out")
        if not copy.exists():
            shutil.copyfile(path, copy)
        generators[scene.scene] = Generator(load_scene(copy), library, copy)
    tasks: list[tuple[str, Path]] = []
    for k in range(n):
        scene, _ = loaded[k % len(loaded)]
        try:
            text = generators[scene.scene].program(f"{seed}:{k + 1}")
        except GenerationError as e:
            raise GeneratedError(str(e)) from None
        file = out / f"G{k + 1}_{scene.scene}.lilo"
        if file.exists() and file.read_text(encoding="utf-8") != text:
            raise GeneratedError(f"{file} is not the program this seed generates: use another --out")
        file.write_text(text, encoding="utf-8")
        tasks.append((f"G{k + 1}", file))
    return tasks


def task_success(record: dict[str, Any]) -> bool:
    """SR 1 and the goal not false (LANGUAGE.md §5)."""
    if "task_success" in record:
        return bool(record["task_success"])
    return bool(record.get("sr")) and record.get("goal") is not False


def _pct(xs: list[float]) -> str:
    return f"{100.0 * sum(xs) / len(xs):.1f}" if xs else "–"


def summary(records: Iterable[dict[str, Any]], scene_of: dict[str, str], by: str = "scenes") -> str:
    """Markdown: task success, SR and AP over all episodes and per group, and where failures came from.

    Args:
        records: the episodes' records.
        scene_of: each task's group (its scene for generated programs; the program for program files).
        by: the group column's heading.
    """
    rows: dict[str, list[dict[str, Any]]] = defaultdict(list)
    every: list[dict[str, Any]] = []
    for r in records:
        rows[scene_of.get(str(r["task"]), "?")].append(r)
        every.append(r)
    lines = [
        f"| {by} | episodes | task success % | SR % | AP % | goal false with SR 1 |",
        "|---|---|---|---|---|---|",
    ]

    def row(name: str, rs: list[dict[str, Any]]) -> str:
        ts = [float(task_success(r)) for r in rs]
        sr = [float(r.get("sr") or 0) for r in rs]
        ap = [float(r.get("ap") or 0.0) for r in rs]
        false_goal = sum(1 for r in rs if r.get("sr") and r.get("goal") is False)
        return f"| {name} | {len(rs)} | {_pct(ts)} | {_pct(sr)} | {_pct(ap)} | {false_goal} |"

    lines.append(row("**all**", every))
    for name in sorted(rows):
        lines.append(row(name, rows[name]))
    kinds: dict[str, int] = defaultdict(int)
    for r in every:
        for failure in r.get("failures") or ():
            kinds[str(failure[1])] += 1
    if kinds:
        listed = ", ".join(f"{k} {v}" for k, v in sorted(kinds.items(), key=lambda kv: -kv[1]))
        lines.append("")
        lines.append(f"Failed executions by kind: {listed}.")
    repaired = [r for r in every if r.get("repair_executions")]
    if repaired:
        held = sum(1 for r in repaired if task_success(r))
        lines.append("")
        lines.append(
            f"Goal repair (docs/interpreter.md) ran in {len(repaired)} episode(s); the goal held after it "
            f"in {held}."
        )
    return "\n".join(lines) + "\n"
