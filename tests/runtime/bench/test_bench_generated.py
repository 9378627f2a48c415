"""`lilo bench --generated N`: generated programs run to task success in the symbolic world (their goals
are what their steps achieve), the bench writes, runs, resumes and summarises them, and a couple run in
the simulator. Generator seeds 1..99 only (development seeds)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lilo_dsl.check import check_file
from lilo_dsl.cli import main
from runtime.bench.generated import shipped_sim_scenes, summary, write_programs
from runtime.bench.results import ResultsFile
from runtime.interpreter import Interpreter
from runtime.symbolic import symbolic_backend


def test_generated_programs_succeed_in_the_symbolic_world(tmp_path: Path) -> None:
    scenes = shipped_sim_scenes()
    assert len(scenes) >= 9
    tasks = write_programs(4 * len(scenes), 17, scenes, tmp_path)
    for _tid, path in tasks:
        checked = check_file(path)
        assert checked.plan is not None and checked.library is not None, checked.diagnostics
        trace = Interpreter(checked.plan, symbolic_backend(checked.plan, checked.scene, checked.library)).run(
            seed=3
        )
        assert trace.task_success and trace.goal is True, path.read_text(encoding="utf-8")


def test_rewriting_the_same_programs_is_a_no_op_and_other_ones_are_refused(tmp_path: Path) -> None:
    from runtime.bench.generated import GeneratedError

    scenes = shipped_sim_scenes()[:2]
    first = write_programs(3, 8, scenes, tmp_path)
    assert write_programs(3, 8, scenes, tmp_path) == first
    with pytest.raises(GeneratedError, match="another --out"):
        write_programs(3, 9, scenes, tmp_path)


def test_bench_generated_runs_resumes_and_reports(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "gen"
    args = [
        "bench",
        "--generated",
        "3",
        "--seed",
        "7",
        "--world",
        "symbolic",
        "--workers",
        "1",
        "--out",
        str(out),
    ]
    assert main(args) == 0
    records = list(ResultsFile(out / "results.jsonl").records())
    assert sorted(r["task"] for r in records) == ["G1", "G2", "G3"]
    assert all(r["task_success"] and r["sr"] == 1 and r["goal"] is True for r in records)
    text = capsys.readouterr().out
    assert "| **all** | 3 | 100.0 | 100.0 | 100.0 | 0 |" in text
    assert (out / "generated.md").read_text(encoding="utf-8").count("| **all** |") == 1
    assert sorted(p.name for p in (out / "programs").glob("*.lilo"))[0].startswith("G1_")
    assert main(args) == 0  # resumed: nothing new to run
    assert len(list(ResultsFile(out / "results.jsonl").records())) == 3
    assert "[1/3]" not in capsys.readouterr().out


def test_bench_generated_refuses_bad_flags(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    base = ["bench", "--world", "symbolic", "--out", str(tmp_path / "o")]
    assert main([*base, "--generated", "0"]) == 2
    assert main([*base, "--generated", "2", "T1"]) == 2
    assert main([*base, "--generated", "2", "--scene", str(tmp_path / "absent.yaml")]) == 2
    assert main([*base, "--scene", "kitchen_org"]) == 2
    bare = tmp_path / "bare.yaml"
    bare.write_text(
        "scene: bare\nobjects:\n  plate_1: {category: plate, kinds: [surface]}\n", encoding="utf-8"
    )
    assert main([*base, "--generated", "2", "--scene", str(bare)]) == 1
    assert "no `layout:`" in capsys.readouterr().err


@pytest.mark.sim
def test_bench_generated_runs_in_the_simulator(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sim"
    code = main(
        [
            "bench",
            "--generated",
            "2",
            "--seed",
            "4",
            "--scene",
            "soup_cheese",
            "--workers",
            "1",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    records = list(ResultsFile(out / "results.jsonl").records())
    assert len(records) == 2 and not any("error" in r for r in records)
    assert all(r["world"] == "sim" and 0.0 <= r["ap"] <= 1.0 for r in records)
    assert all(isinstance(r["task_success"], bool) for r in records)
    assert json.loads(json.dumps(records))  # the records are plain JSON


def test_the_summary_counts_the_episodes_that_repaired_their_goal() -> None:
    records = [
        {"task": "G1", "sr": 1, "ap": 1.0, "goal": True, "task_success": True, "repair_executions": 2},
        {"task": "G2", "sr": 1, "ap": 1.0, "goal": False, "task_success": False, "repair_executions": 5},
        {"task": "G3", "sr": 1, "ap": 1.0, "goal": True, "task_success": True, "repair_executions": 0},
    ]
    text = summary(records, {"G1": "a", "G2": "a", "G3": "b"})
    assert "Goal repair (docs/interpreter.md) ran in 2 episode(s); the goal held after it in 1." in text
    assert "repair" not in summary(records[2:], {"G3": "b"})


def test_bench_of_program_files_reports_each_program(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Program files get task success per program in ``programs.md``, not a Table 1 of empty cells."""
    shipped = Path(__file__).resolve().parents[3] / "tasks"
    mine = tmp_path / "mine.lilo"
    mine.write_text((shipped / "soup_cheese.lilo").read_text(encoding="utf-8"), encoding="utf-8")
    out = tmp_path / "o"
    args = [
        "bench",
        str(mine),
        "T1",
        "--trials",
        "2",
        "--world",
        "symbolic",
        "--workers",
        "1",
        "--out",
        str(out),
    ]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "| program | episodes | task success % |" in text
    assert "| mine | 2 | 100.0 | 100.0 | 100.0 | 0 |" in text and "| T1 | 2 | 100.0 |" in text
    assert "Pi0.5 (paper)" not in text
    assert (out / "programs.md").read_text(encoding="utf-8").count("| **all** | 4 |") == 1
    assert not (out / "table1.md").exists()
