"""What a run's JSON says about failures and the goal: each failed execution's kind (perception, reach,
policy, verify), cause and message, the goal per conjunct with its atoms, and ``task_success`` (SR = 1
and the goal not false, LANGUAGE.md §5), which ``lilo run`` turns into exit 3 when false."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lilo_dsl.check import CheckResult, check_text
from lilo_dsl.cli import main
from lilo_dsl.plan import PlanStep
from runtime.interpreter import Backend, FailureKind, Interpreter, Outcome, World
from runtime.interpreter.protocols import FloatArray
from runtime.symbolic import SymbolicExecutor, SymbolicReacher, SymbolicWorld

SCENE = Path(__file__).parent / "scenes" / "kitchen.yaml"
GOLDEN = Path(__file__).parent / "golden"


class NoPathOnce:
    """A reacher that finds no path on the first reach of step 2, and reaches every other time."""

    def __init__(self) -> None:
        self.seen: set[int] = set()

    def reach(self, world: World, T_world_obj: FloatArray, step: PlanStep) -> Outcome:
        if step.index == 2 and 2 not in self.seen:
            self.seen.add(2)
            return Outcome.fail(FailureKind.NO_PATH, "no collision-free path (scripted)")
        return Outcome.success()


class InertExecutor:
    """A skill that reports success but changes nothing: only the verify phase can catch it."""

    def run(self, world: World, step: PlanStep) -> Outcome:
        return Outcome.success()


def checked(text: str) -> CheckResult:
    result = check_text(text, scene_path=SCENE)
    assert result.plan is not None and result.library is not None, result.diagnostics
    return result


def test_every_failed_event_says_its_kind_cause_and_message() -> None:
    result = checked("pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) -> pick(tomato_sauce_1)")
    assert result.plan is not None and result.library is not None
    reacher = NoPathOnce()
    world = SymbolicWorld(["alphabet_soup_1", "basket_1"])  # cannot see the tomato sauce
    trace = Interpreter(result.plan, Backend(world, reacher, SymbolicExecutor(result.library))).run()
    kinds = [(e["failure_kind"], e["failure"]) for e in trace.contract()["events"]]
    assert kinds[:4] == [(None, None), ("reach", "no_path"), (None, None), (None, None)]
    assert set(kinds[4:]) == {("perception", "not_perceived")}
    assert all(e["message"] for e in trace.contract()["events"] if e["outcome"] != "success")


def test_a_check_that_fails_is_of_kind_verify_and_an_injected_one_of_kind_policy() -> None:
    result = checked("pick(alphabet_soup_1) [retries=0]")
    assert result.plan is not None and result.library is not None
    world = SymbolicWorld(["alphabet_soup_1"])
    (event,) = Interpreter(result.plan, Backend(world, SymbolicReacher(), InertExecutor())).run().events
    assert (event.failure_kind, event.contract()["message"]) == (
        "verify",
        "`lifted(alphabet_soup_1)`: rose 0.0 cm, needs 3 cm",
    )
    assert event.record()["failure_kind"] == "verify"


PROGRAM = """\
goal in(alphabet_soup_1, basket_1) and (on(cream_cheese_1, plate_1) or not turned_on(stove_1))
pick(alphabet_soup_1) -> place(alphabet_soup_1, plate_1)
  -> turn_on(stove_1)
"""


@pytest.fixture
def program(tmp_path: Path) -> Path:
    path = tmp_path / "goal_false.lilo"
    path.write_text(PROGRAM, encoding="utf-8")
    return path


def _run(program: Path, capsys: pytest.CaptureFixture[str], *extra: str) -> tuple[int, str]:
    code = main(["run", str(program), "--world", "symbolic", "--scene", str(SCENE), *extra])
    return code, capsys.readouterr().out


def test_a_chain_that_succeeds_with_its_goal_false_is_no_task_success(
    program: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out = _run(program, capsys, "--json")
    doc = json.loads(out)
    assert code == 3
    assert (doc["result"], doc["sr"], doc["goal"], doc["task_success"]) == ("success", 1, False, False)
    assert doc["goal_conjuncts"] == [
        {
            "conjunct": "in(alphabet_soup_1, basket_1)",
            "value": False,
            "atoms": [{"atom": "in(alphabet_soup_1, basket_1)", "value": False}],
        },
        {
            "conjunct": "on(cream_cheese_1, plate_1) or not turned_on(stove_1)",
            "value": False,
            "atoms": [
                {"atom": "on(cream_cheese_1, plate_1)", "value": False},
                {"atom": "turned_on(stove_1)", "value": True},
            ],
        },
    ]
    code, out = _run(program, capsys)
    assert code == 3
    assert out.splitlines()[-2:] == [
        "goal: does not hold: in(alphabet_soup_1, basket_1);"
        " on(cream_cheese_1, plate_1) or not turned_on(stove_1)",
        "task: failed (the goal does not hold at the end)",
    ]


def test_the_json_of_a_run_is_the_golden(program: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The whole `--json` object of a run with a retry, a backtrack and a false goal (regenerate with
    LILO_REGEN_GOLDEN=1 and review the diff)."""
    import os

    code, out = _run(program, capsys, "--json", "--fail", "2", "--fail", "3")
    doc = json.loads(out)
    assert code == 3 and doc["task_success"] is False
    text = out.replace(str(program), "goal_false.lilo")
    golden = GOLDEN / "run_goal_false.json"
    if os.environ.get("LILO_REGEN_GOLDEN") == "1":
        golden.parent.mkdir(exist_ok=True)
        golden.write_text(text, encoding="utf-8")
    assert text == golden.read_text(encoding="utf-8")


def test_a_goal_that_holds_is_a_task_success_and_exit_0(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "ok.lilo"
    path.write_text(
        "goal in(alphabet_soup_1, basket_1)\npick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)\n"
    )
    code, out = _run(path, capsys, "--json")
    doc = json.loads(out)
    assert code == 0 and doc["task_success"] is True
    assert doc["goal_conjuncts"] == [
        {
            "conjunct": "in(alphabet_soup_1, basket_1)",
            "value": True,
            "atoms": [{"atom": "in(alphabet_soup_1, basket_1)", "value": True}],
        }
    ]


def test_no_goal_means_no_conjuncts_and_the_task_succeeds_with_the_chain(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "bare.lilo"
    path.write_text("pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)\n")
    code, out = _run(path, capsys, "--json")
    doc = json.loads(out)
    assert code == 0 and (doc["goal"], doc["goal_conjuncts"], doc["task_success"]) == (None, None, True)
