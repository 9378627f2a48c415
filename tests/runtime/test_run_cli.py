"""``lilo run``: the text trace, exactly the JSON of LANGUAGE.md §6, the trace file, failure injection
flags, the exit codes, and no heavy imports for a symbolic run."""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from lilo_dsl import cli as lilo_cli
from runtime.cli import register_run
from runtime.interpreter import Backend, WorldError
from runtime.interpreter.protocols import FloatArray, Outcome
from runtime.symbolic import SymbolicExecutor, SymbolicReacher, SymbolicWorld
from runtime.worlds import WORLDS, WorldRequest

SCENE = Path(__file__).parent / "interpreter" / "scenes" / "kitchen.yaml"
PROGRAM = """task soup "Soup in the basket"
goal in(alphabet_soup_1, basket_1)
pick(alphabet_soup_1)
  -> place(alphabet_soup_1, basket_1)
  -> turn_on(stove_1)
"""
LINE = re.compile(
    r"^\S+:\d+:\d+  step \d+ \S.*  exec \d+( \(after releasing \w+\))?  (success|failure|skipped)"
)


@pytest.fixture
def program(tmp_path: Path) -> Path:
    path = tmp_path / "soup.lilo"
    path.write_text(PROGRAM, encoding="utf-8")
    return path


def lilo(*argv: str | Path) -> list[str]:
    return [str(a) for a in argv]


def main(argv: list[str]) -> int:
    """``lilo run`` through its own handler (``lilo`` itself is tested once below)."""
    parser = argparse.ArgumentParser(prog="lilo")
    register_run(parser.add_subparsers())
    args = parser.parse_args(argv)
    code: int = args.func(args)
    return code


def test_lilo_dispatches_run_through_its_entry_point(
    program: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert lilo_cli.main(lilo("run", program, "--world", "symbolic", "--scene", SCENE, "--json")) == 0
    assert json.loads(capsys.readouterr().out)["result"] == "success"


def test_text_trace_has_one_line_per_event_with_the_steps_position(
    program: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(lilo("run", program, "--world", "symbolic", "--scene", SCENE, "--fail", "2"))
    out = capsys.readouterr().out.splitlines()
    assert code == 0
    assert out[:5] == [
        f"{program}:3:1  step 1 pick(alphabet_soup_1)  exec 1  success  -> next step 2",
        f"{program}:4:6  step 2 place(alphabet_soup_1, basket_1)  exec 1  failure [injected]"
        "  -> backtrack to step 1",
        f"{program}:3:1  step 1 pick(alphabet_soup_1)  exec 2 (after releasing alphabet_soup_1)  success"
        "  -> next step 2",
        f"{program}:4:6  step 2 place(alphabet_soup_1, basket_1)  exec 2  success  -> next step 3",
        f"{program}:5:6  step 3 turn_on(stove_1)  exec 1  success  -> done",
    ]
    assert all(LINE.match(line) for line in out[:5])
    assert out[5] == "result: success"
    assert re.fullmatch(r"SR 1  AP 1\.000 \(3/3\)  goal holds  executions 5  time \d+\.\d{3} s", out[6])


CONTRACT_KEYS = ["result", "reason", "steps", "completed", "sr", "ap", "goal"]
"""LANGUAGE.md §6's keys, in its order; docs/interpreter.md adds `task_success` and `goal_conjuncts`
before the events, and `failure_kind`, `failure` and `message` to each event."""
EVENT_KEYS = ["step", "call", "execution", "outcome", "decision", "goto"]


def test_json_has_the_contracts_keys_then_the_documented_ones(
    program: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    fails = ["--fail", "3", "--fail", "3:2", "--fail", "3:3", "--fail", "3:4"]
    code = main([*lilo("run", program, "--world", "symbolic", "--scene", SCENE, "--json"), *fails])
    doc = json.loads(capsys.readouterr().out)
    assert code == 3
    assert list(doc) == [*CONTRACT_KEYS, "task_success", "goal_conjuncts", "events"]
    assert {k: doc[k] for k in list(doc)[:7]} == {
        "result": "failure",
        "reason": "exhausted",
        "steps": 3,
        "completed": 2,
        "sr": 0,
        "ap": 2 / 3,
        "goal": True,
    }
    assert doc["task_success"] is False
    assert all(list(e) == [*EVENT_KEYS, "failure_kind", "failure", "message"] for e in doc["events"])
    assert doc["events"][2:] == [
        {
            "step": 3,
            "call": "turn_on(stove_1)",
            "execution": n,
            "outcome": "failure",
            "decision": d,
            "goto": g,
            "failure_kind": "policy",
            "failure": "injected",
            "message": f"injected failure of execution {n}",
        }
        for n, d, g in [(1, "retry", 3), (2, "retry", 3), (3, "retry", 3), (4, "abort", None)]
    ]
    assert all((e["failure_kind"], e["failure"], e["message"]) == (None, None, "") for e in doc["events"][:2])


def test_fail_rate_is_deterministic_for_a_seed(program: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = lilo("run", program, "--world", "symbolic", "--scene", SCENE, "--json", "--fail-rate", "0.5")
    outs = []
    for seed in ("3", "3", "4"):
        main([*args, "--seed", seed])
        outs.append(capsys.readouterr().out)
    assert outs[0] == outs[1]
    assert json.loads(outs[0])["events"] != json.loads(outs[2])["events"] or outs[0] == outs[2]


def test_trace_file_has_every_event_then_a_summary(
    program: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    trace = tmp_path / "run.jsonl"
    code = main(
        lilo(
            "run", program, "--world", "symbolic", "--scene", SCENE, "--trace", trace, "--json", "--fail", "1"
        )
    )
    doc = json.loads(capsys.readouterr().out)
    lines = [json.loads(line) for line in trace.read_text(encoding="utf-8").splitlines()]
    assert code == 0 and len(lines) == len(doc["events"]) + 1
    events, summary = lines[:-1], lines[-1]
    assert [e["kind"] for e in events] == ["event"] * len(events) and summary["kind"] == "summary"
    assert [{k: e[k] for k in doc["events"][0]} for e in events] == doc["events"]
    first = events[0]
    assert (first["file"], first["line"], first["column"], first["phase"], first["failure"]) == (
        str(program),
        3,
        1,
        "interact",
        "injected",
    )
    assert first["duration_s"] >= 0.0 and first["message"] == "injected failure of execution 1"
    assert {k: summary[k] for k in ("result", "reason", "steps", "completed", "sr", "ap", "goal")} == {
        k: doc[k] for k in ("result", "reason", "steps", "completed", "sr", "ap", "goal")
    }
    assert (summary["executions"], summary["task"], summary["world"], summary["seed"]) == (
        4,
        "soup",
        "symbolic",
        0,
    )


def test_program_errors_are_printed_as_lilo_check_prints_them(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.lilo"
    bad.write_text("pick(alphabet_sop) -> place(alphabet_soup_1, baskett)\n", encoding="utf-8")
    assert lilo_cli.main(lilo("check", bad, "--scene", SCENE)) == 1
    checked = capsys.readouterr().err
    assert main(lilo("run", bad, "--world", "symbolic", "--scene", SCENE)) == 1
    ran = capsys.readouterr()
    diagnostics = checked.rsplit("lilo check:", 1)[0]
    assert "L201" in diagnostics and ran.err.startswith(diagnostics) and ran.out == ""
    assert lilo_cli.main(lilo("check", bad, "--scene", SCENE, "--json")) == 1
    checked_json = capsys.readouterr().out
    assert main(lilo("run", bad, "--world", "symbolic", "--scene", SCENE, "--json")) == 1
    assert capsys.readouterr().out == checked_json


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--fail", "x"], "`--fail x`: expected STEP or STEP:EXEC"),
        (["--fail", "2:0"], "`--fail 2:0`: expected STEP or STEP:EXEC"),
        (["--fail", "9"], "`--fail 9:1`: the program has 3 steps"),
        (["--fail-rate", "1.5"], "`--fail-rate 1.5`: the rate must lie between 0 and 1"),
    ],
)
def test_bad_injections_are_usage_errors(
    program: Path, extra: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(lilo("run", program, "--world", "symbolic", "--scene", SCENE, *extra)) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_a_missing_file_is_a_usage_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(lilo("run", tmp_path / "nope.lilo", "--world", "symbolic")) == 2
    assert "cannot read" in capsys.readouterr().err


def test_the_sim_world_needs_a_scene(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bare = tmp_path / "bare.lilo"
    bare.write_text("pick(a) -> place(a, b)\n")
    assert main(lilo("run", bare, "--world", "sim")) == 2
    assert "needs a scene" in capsys.readouterr().err


def test_record_needs_the_sim_world(
    program: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run.gif"
    assert main(lilo("run", program, "--world", "symbolic", "--scene", SCENE, "--record", out)) == 2
    assert "--record needs --world sim" in capsys.readouterr().err
    assert not out.exists()


def test_an_unwritable_trace_file_is_a_usage_error(
    program: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    where = tmp_path / "no" / "such" / "dir" / "t.jsonl"
    assert main(lilo("run", program, "--world", "symbolic", "--scene", SCENE, "--trace", where)) == 2
    assert "cannot write the trace file" in capsys.readouterr().err


class _CrashingWorld(SymbolicWorld):
    def perceive(self, name: str) -> FloatArray | Outcome:
        if name == "basket_1":
            raise WorldError("policy server at 127.0.0.1:8000 closed the connection")
        return super().perceive(name)


def _crashing(request: WorldRequest) -> Backend:
    assert request.scene is not None
    world = _CrashingWorld(request.scene.objects)
    return Backend(world, SymbolicReacher(), SymbolicExecutor(request.library))


def test_a_broken_world_exits_4(
    program: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(WORLDS, "crashing", _crashing)
    assert main(lilo("run", program, "--world", "crashing", "--scene", SCENE, "--json")) == 4
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert (doc["result"], doc["reason"], doc["events"][-1]["decision"]) == ("failure", "world", "abort")
    assert "policy server at 127.0.0.1:8000 closed the connection" in captured.err


def test_a_symbolic_run_imports_no_simulator_or_torch(program: Path) -> None:
    script = (
        "import sys\n"
        "from lilo_dsl.cli import main\n"
        f"code = main(['run', {str(program)!r}, '--world', 'symbolic',"
        f" '--scene', {str(SCENE)!r}, '--json'])\n"
        "heavy = sorted(m for m in ('torch', 'pybullet', 'cv2', 'pytorch_kinematics') if m in sys.modules)\n"
        "print('HEAVY', heavy, code, file=sys.stderr)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=60, check=False
    )
    assert "HEAVY [] 0" in done.stderr, done.stderr
    assert json.loads(done.stdout)["result"] == "success"


def _unstartable(request: WorldRequest) -> Backend:
    raise WorldError("no policy server answers at 127.0.0.1:8000")


def test_a_world_that_cannot_start_exits_4(
    program: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(WORLDS, "unstartable", _unstartable)
    assert main(lilo("run", program, "--world", "unstartable", "--scene", SCENE)) == 4
    assert "no policy server answers at 127.0.0.1:8000" in capsys.readouterr().err
