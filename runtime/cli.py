"""``lilo run``: check a program, run it in a world with the recovery rules of LANGUAGE.md §5, and print
a text trace or the JSON of LANGUAGE.md §6. Registered through the ``lilo.commands`` entry point; the
handler imports the runtime only when called.

Exit codes: 0 the task succeeded (SR 1 and the goal not false), 1 the program has errors, 2 bad usage
or a missing file, 3 the task ran and failed (a step exhausted, the budget, a skip, or the goal false at
the end), 4 the world or a policy server broke.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path
from typing import Any

from runtime import argtypes

EXIT_OK, EXIT_ERRORS, EXIT_USAGE, EXIT_FAILED, EXIT_WORLD = 0, 1, 2, 3, 4


def register_run(sub: Any) -> None:
    """Add the ``run`` subcommand."""
    from runtime.worlds import WORLDS

    p = sub.add_parser("run", help="run a program in a world (symbolic dry run or simulator)")
    p.add_argument("file", metavar="FILE")
    p.add_argument("--world", choices=sorted(WORLDS), default="sim", help="where to run (default: sim)")
    p.add_argument("--scene", type=Path, metavar="PATH", help="scene manifest (wins over the `scene` header)")
    p.add_argument(
        "--skills", type=Path, metavar="PATH", help="skill library (wins over the `skills` header)"
    )
    p.add_argument(
        "--seed",
        type=argtypes.seed,
        default=0,
        metavar="N",
        help="seed of the world and of --fail-rate (default 0)",
    )
    p.add_argument("--json", action="store_true", help="print the run as JSON on stdout (LANGUAGE.md §6)")
    p.add_argument("--trace", type=Path, metavar="PATH", help="write a JSON-lines trace, one line per event")
    p.add_argument(
        "--fail",
        action="append",
        default=[],
        metavar="STEP[:EXEC]",
        help="make the EXEC-th execution (default 1) of step STEP fail; repeatable",
    )
    p.add_argument(
        "--fail-rate",
        type=float,
        default=0.0,
        metavar="P",
        help="make each execution fail with probability P",
    )
    p.add_argument(
        "--policy",
        default="embedded",
        metavar="POLICY",
        help="skill policy of the sim world: embedded, embedded:LEVEL (clean, noisy-80 or a number), "
        "learned[:CHECKPOINT] (the learned wrist-image policy; without a path the shipped checkpoint), "
        "openpi://HOST:PORT or http://HOST:PORT (default: embedded)",
    )
    p.add_argument(
        "--ablation",
        choices=("no-reaching", "no-masking", "no-repair"),
        default=None,
        help="run the sim world without reaching (the policy starts where the last skill ended) or "
        "without masking the wrist image (only for a policy that reads pixels); or, in any world, "
        "without goal repair (a path that succeeded ends there even when its goal is false)",
    )
    p.add_argument("--gui", action="store_true", help="open a simulator window (where a display exists)")
    p.add_argument(
        "--record", type=Path, metavar="PATH", help="write a GIF or MP4 of the third-person and wrist views"
    )
    p.add_argument(
        "--report",
        type=Path,
        metavar="PATH",
        help="write an HTML report of the run (steps, timeline, time, failures, recording frames)",
    )
    p.set_defaults(func=run_command)


def time_split(timings: Any, total_s: float) -> str:
    """Where the time of an embodied run went: planning, arm motion, skills (and policy inference)."""
    rest = max(0.0, total_s - timings.reach_plan_s - timings.reach_move_s - timings.skill_s)
    return (
        f"time: reach planning {timings.reach_plan_s:.1f} s ({timings.reaches} reaches), arm motion "
        f"{timings.reach_move_s:.1f} s, skills {timings.skill_s:.1f} s ({timings.skills}; policy "
        f"{timings.policy_s:.1f} s), other {rest:.1f} s"
    )


def _err(message: str) -> None:
    print(f"lilo run: {message}", file=sys.stderr)


class _StderrLines(logging.Handler):
    """Says each warning of the remote-policy clients (a connect retry) on stderr, one line each."""

    def emit(self, record: logging.LogRecord) -> None:
        _err(record.getMessage())


def _say_policy_warnings() -> None:
    log = logging.getLogger("runtime.interaction.remote")
    if not any(isinstance(h, _StderrLines) for h in log.handlers):
        handler = _StderrLines(logging.WARNING)
        log.addHandler(handler)


def run_command(args: argparse.Namespace) -> int:
    """Handle ``lilo run``; returns the exit code."""
    from lilo_dsl.check import check_file
    from lilo_dsl.diagnostics import render_json, render_text, summary_line
    from lilo_dsl.worlds import config_diagnostics
    from lilo_dsl.yamlio import ConfigError
    from runtime.interpreter import FailureSchedule, InjectionError, Interpreter, WorldError
    from runtime.interpreter.render import TextTrace, TraceFile, summary_lines
    from runtime.worlds import WorldRequest, WorldUnavailable, build_backend

    try:
        schedule = FailureSchedule(args.fail, rate=args.fail_rate, seed=args.seed)
    except InjectionError as e:
        _err(str(e))
        return EXIT_USAGE
    result = check_file(Path(args.file), scene_path=args.scene, skills_path=args.skills)
    if result.diagnostics:
        if args.json and not result.ok:
            print(render_json(result.diagnostics))
        else:
            print(render_text(result.diagnostics, {result.file: result.text}), file=sys.stderr, end="")
    if any(d.code == "E001" for d in result.diagnostics):
        return EXIT_USAGE
    if not result.ok or result.plan is None or result.library is None:
        if not args.json:
            _err(summary_line(result.diagnostics))
        return EXIT_ERRORS
    plan = result.plan
    try:
        schedule.validate(len(plan.steps))
    except InjectionError as e:
        _err(str(e))
        return EXIT_USAGE
    if args.ablation not in (None, "no-repair"):
        from runtime.ablations import refusal

        refused = (
            "--ablation needs --world sim" if args.world != "sim" else refusal(args.policy, args.ablation)
        )
        if refused is not None:
            _err(refused)
            return EXIT_USAGE
    if args.report is not None and not (args.report.parent.is_dir() and not args.report.is_dir()):
        _err(f"cannot write the report `{args.report}`: no such directory")
        return EXIT_USAGE
    import time

    _say_policy_warnings()
    try:
        recorder = None
        if args.record is not None:
            if args.world != "sim":
                _err("--record needs --world sim")
                return EXIT_USAGE
            from runtime.embodied import Recorder

            recorder = Recorder(args.record)

        def attach(world: Any) -> None:
            if recorder is not None:
                world.step_listeners.append(recorder)

        request = WorldRequest(
            plan,
            result.scene,
            result.library,
            args.seed,
            time.monotonic,
            policy=args.policy,
            gui=args.gui,
            ablation=None if args.ablation == "no-repair" else args.ablation,
            attach=attach,
        )
        backend = build_backend(args.world, request)
    except WorldUnavailable as e:
        _err(str(e))
        return EXIT_USAGE
    except ConfigError as e:  # a layout the simulator cannot place with this seed
        diagnostics = config_diagnostics(e)
        if args.json:
            print(render_json(diagnostics))
        else:
            print(render_text(diagnostics, {}), file=sys.stderr, end="")
            _err(summary_line(diagnostics))
        return EXIT_ERRORS
    except WorldError as e:
        _err(f"the {args.world} world broke before the run: {e}")
        return EXIT_WORLD
    listeners: list[Any] = [] if args.json else [TextTrace(sys.stdout, elapsed=args.world != "symbolic")]
    trace_file = TraceFile(args.trace) if args.trace else None
    try:
        if trace_file is not None:
            trace_file.__enter__()
            listeners.append(trace_file)
    except OSError as e:
        _err(f"cannot write the trace file `{args.trace}`: {e.strerror or e}")
        return EXIT_USAGE
    try:
        interp = Interpreter(
            plan,
            backend,
            inject=schedule,
            listeners=listeners,
            world_name=args.world,
            repair=args.ablation != "no-repair",
        )
        trace = interp.run(seed=args.seed)
        if trace_file is not None:
            trace_file.finish(trace)
    finally:
        if trace_file is not None:
            trace_file.__exit__(None, None, None)
        if recorder is not None:
            recorder.close()
        from runtime.embodied.policies import close_policy

        close_policy(backend)
    timings = getattr(backend.executor, "timings", None)
    if args.report is not None:
        code = _write_report(
            args, trace, result.text, time_split(timings, trace.duration_s) if timings else None
        )
        if code != EXIT_OK:
            return code
    if args.json:
        print(json.dumps(trace.contract(), indent=2, ensure_ascii=False))
    else:
        print("\n".join(summary_lines(trace)))
        if timings is not None:
            print(time_split(timings, trace.duration_s))
        if recorder is not None:
            print(f"recorded {recorder.frames} frames to {args.record}")
        if args.report is not None:
            print(f"report: {args.report}")
    if trace.reason == "world":
        _err(trace.message)
        return EXIT_WORLD
    # The task succeeded when SR = 1 and the goal is not false (LANGUAGE.md §5): a chain that ran to its
    # end with the goal false is a task that ran and failed.
    return EXIT_OK if trace.task_success else EXIT_FAILED


def _write_report(args: argparse.Namespace, trace: Any, program: str, timings: str | None) -> int:
    """Write ``--report``: the trace's records as the trace file has them, with the recording's frames."""
    from runtime.report.cli import write_html
    from runtime.report.frames import sample_frames
    from runtime.report.html import render_report
    from runtime.report.load import TraceError, TraceRecords

    records = TraceRecords(str(args.trace or args.file), [e.record() for e in trace.events], trace.summary())
    frames = None
    if args.record is not None:
        try:
            sampled, total = sample_frames(args.record)
            frames = (sampled, total, str(args.record))
        except TraceError as e:
            _err(f"the report has no frames: {e}")
    try:
        write_html(args.report, render_report(records, program, frames=frames, timings=timings))
    except OSError as e:
        _err(f"cannot write the report `{args.report}`: {e.strerror or e}")
        return EXIT_USAGE
    return EXIT_OK
