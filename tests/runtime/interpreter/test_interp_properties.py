"""Property tests: for random programs over a symbolic scene and random failure schedules, a run always
terminates, never executes more steps than its budget, follows its own gotos, and is deterministic
for a seed."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lilo_dsl.check import CheckResult, check_text
from lilo_dsl.plan import Plan
from runtime.interpreter import FailureSchedule, Interpreter
from runtime.interpreter.inject import FailSpec
from runtime.interpreter.trace import Trace
from runtime.symbolic import symbolic_backend
from runtime.testing import run_symbolic

SCENE = Path(__file__).parent / "scenes" / "kitchen.yaml"
GRASPABLE = ("alphabet_soup_1", "cream_cheese_1", "tomato_sauce_1", "black_bowl_1")
TARGETS = ("basket_1", "plate_1", "stove_1", "bottom_drawer")
ON_FAIL = ("recover", "retry", "backtrack", "skip", "fail")


@st.composite
def options(draw: st.DrawFn) -> str:
    opts = []
    if draw(st.booleans()):
        opts.append(f"retries={draw(st.integers(0, 3))}")
    if draw(st.booleans()):
        opts.append(f"on_fail={draw(st.sampled_from(ON_FAIL))}")
    return f" [{', '.join(opts)}]" if opts else ""


@st.composite
def place(draw: st.DrawFn, obj: str) -> str:
    target = draw(st.sampled_from([t for t in (*TARGETS, "black_bowl_1") if t != obj]))
    return f"place({obj}, {target}){draw(options())}"


@st.composite
def neutral(draw: st.DrawFn, depth: int = 0) -> str:
    """A piece of chain that starts and ends with an empty hand."""
    kind = draw(
        st.sampled_from(["pair", "pair", "switch", "drawer"] + (["group", "alt"] if depth < 2 else []))
    )
    if kind == "pair":
        obj = draw(st.sampled_from(GRASPABLE))
        places = draw(st.lists(place(obj), min_size=1, max_size=2))
        return f"pick({obj}){draw(options())} -> {' | '.join(places)}"
    if kind == "switch":
        return f"turn_on(stove_1){draw(options())}"
    if kind == "drawer":
        return f"{draw(st.sampled_from(['open', 'close']))}(bottom_drawer){draw(options())}"
    if kind == "group":
        body = " -> ".join(draw(st.lists(neutral(depth + 1), min_size=1, max_size=3)))
        retries = draw(st.integers(0, 2))
        return "{ " + body + " }" + (f" [retries={retries}]" if retries else "")
    choices = draw(st.lists(neutral(depth + 1).map(lambda s: "{ " + s + " }"), min_size=2, max_size=3))
    return " | ".join(choices)


@st.composite
def programs(draw: st.DrawFn) -> str:
    budget = draw(
        st.sampled_from(
            ["", "budget(attempts=7)\n", "budget(retries=1)\n", "budget(attempts=40, retries=0)\n"]
        )
    )
    return budget + " -> ".join(draw(st.lists(neutral(), min_size=1, max_size=4)))


def schedules(n_steps: int) -> st.SearchStrategy[list[tuple[int, int]]]:
    return st.lists(st.tuples(st.integers(1, n_steps), st.integers(1, 6)), max_size=12)


def checked(text: str) -> CheckResult:
    result = check_text(text, scene_path=SCENE)
    assert result.plan is not None, [d.message for d in result.diagnostics]
    return result


def run(result: CheckResult, fail: list[FailSpec] | None = None, rate: float = 0.0, seed: int = 0) -> Trace:
    """One symbolic run of an already checked program (checking once keeps the examples fast)."""
    assert result.plan is not None and result.library is not None
    backend = symbolic_backend(result.plan, result.scene, result.library)
    schedule = FailureSchedule(fail or [], rate=rate, seed=seed)
    return Interpreter(result.plan, backend, inject=schedule).run(seed=seed)


def full(trace: Trace) -> list[tuple[object, ...]]:
    return [(e.step, e.execution, e.outcome, e.decision, e.goto, e.failure, e.released) for e in trace.events]


def assert_well_formed(plan: Plan, trace: Trace) -> None:
    n = len(plan.steps)
    assert trace.executions <= plan.budget.attempts
    assert 0 <= trace.completed <= n and trace.steps == n
    seen: dict[int, int] = {}
    for k, e in enumerate(trace.events):
        seen[e.step] = seen.get(e.step, 0) + 1
        assert e.execution == seen[e.step]
        assert 1 <= e.step <= n and (e.goto is None or 1 <= e.goto <= n)
        assert (e.outcome == "success") == (e.decision in ("next", "done"))
        assert (e.outcome == "skipped") == (e.decision == "skip")
        if k + 1 < len(trace.events):
            assert e.goto == trace.events[k + 1].step, "each event's goto is the next event's step"
        step = plan.step(e.step)
        if e.decision == "backtrack" and step.on_fail == "recover":
            target = plan.step(e.goto or 0)
            assert target.skill == "pick" and target.objects[0] == step.needs_held
    last = trace.events[-1] if trace.events else None
    if trace.reason == "budget":
        assert trace.executions == plan.budget.attempts and last is not None and last.goto is not None
    elif trace.reason == "exhausted":
        assert last is not None and last.decision == "abort"
    else:
        assert last is not None and last.goto is None and last.decision in ("done", "skip")
        assert (trace.reason == "skipped") == any(e.outcome == "skipped" for e in trace.events)
    assert trace.sr == (1 if trace.result == "success" else 0)
    assert (trace.result == "success") == (trace.reason is None)
    if trace.result == "success":
        assert trace.completed == n and trace.goal is None


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_scheduled_failures_terminate_within_budget_and_repeat(data: st.DataObject) -> None:
    result = checked(data.draw(programs()))
    assert result.plan is not None
    fail: list[FailSpec] = list(data.draw(schedules(len(result.plan.steps))))
    trace = run(result, fail)
    assert_well_formed(result.plan, trace)
    assert full(run(result, fail)) == full(trace)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(programs(), st.floats(0.0, 0.9), st.integers(0, 2**31))
def test_random_failures_terminate_within_budget_and_are_deterministic_per_seed(
    text: str, rate: float, seed: int
) -> None:
    result = checked(text)
    assert result.plan is not None
    trace = run(result, rate=rate, seed=seed)
    assert_well_formed(result.plan, trace)
    again = run(result, rate=rate, seed=seed)
    assert full(again) == full(trace) and again.contract() == trace.contract()


def test_a_fallback_reaches_the_goal_of_the_alternative_taken() -> None:
    text = (
        "goal in(alphabet_soup_1, basket_1) and on(cream_cheese_1, plate_1) and closed(bottom_drawer)\n"
        "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)"
        " -> { pick(cream_cheese_1) -> place(cream_cheese_1, stove_1) [on_fail=fail]"
        " | place(cream_cheese_1, plate_1) }"
        " -> close(bottom_drawer)"
    )
    trace = run_symbolic(text, scene=SCENE, fail=[4])
    assert trace.decisions()[3:5] == [(4, "fallback", 5), (5, "next", 6)]
    assert trace.goal is True and trace.result == "success"
