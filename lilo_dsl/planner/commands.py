"""The planner commands of ``lilo``: ``grammar``, ``convert``, ``prompt`` and ``plan``.

Registered by :mod:`lilo_dsl.cli`; this module imports nothing heavy, each handler imports what it
needs. Exit codes as LANGUAGE.md §6: 0 ok, 1 the program (or JSON) has errors, 2 bad usage or a
missing or invalid scene or library file, 4 the chat endpoint broke (``plan``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

EXIT_OK, EXIT_ERRORS, EXIT_USAGE, EXIT_SERVER = 0, 1, 2, 4


def _world(args: argparse.Namespace, need_scene: bool) -> tuple[Any, Any, int]:
    """(scene or None, library, 0) or (None, None, exit code) after printing why."""
    from ..diagnostics import render_text
    from ..worlds import Worlds

    worlds = Worlds()
    here = Path.cwd()
    library, diags = worlds.library(args.skills, None, here, "<cli>", None)
    scene = None
    if args.scene is not None:
        scene, more = worlds.scene(args.scene, None, here, "<cli>", None)
        diags += more
    elif need_scene:
        print("lilo: --scene PATH is required", file=sys.stderr)
        return None, None, EXIT_USAGE
    if diags:
        # As in `lilo check` and `lilo run`: a file that cannot be found or read is a usage error (2),
        # a scene or library with errors in it is an input with errors (1).
        print(render_text(diags, {}), file=sys.stderr, end="")
        return None, None, EXIT_USAGE if any(d.code == "E001" for d in diags) else EXIT_ERRORS
    return scene, library, EXIT_OK


def cmd_grammar(args: argparse.Namespace) -> int:
    from .emit import to_gbnf, to_lark
    from .gmodel import generic
    from .specialise import specialise

    if args.scene is None and args.skills is None:
        model = generic()
    else:
        scene, library, code = _world(args, need_scene=False)
        if code:
            return code
        model = specialise(library, scene, hand=not args.free_hand)
    sys.stdout.write(to_lark(model) if args.format == "lark" else to_gbnf(model))
    return EXIT_OK


def cmd_convert(args: argparse.Namespace) -> int:
    from ..diagnostics import render_text
    from ..textio import read_text
    from .flat import FlatError, from_json_text, to_json_text

    try:
        text = read_text(Path(args.file))
    except (OSError, UnicodeDecodeError) as e:
        print(f"lilo: cannot read `{args.file}`: {getattr(e, 'strerror', None) or e}", file=sys.stderr)
        return EXIT_USAGE
    if args.to == "json":
        out, diags = to_json_text(text)
        if out is None:
            print(
                render_text([d.model_copy(update={"file": args.file}) for d in diags], {args.file: text}),
                file=sys.stderr,
                end="",
            )
            return EXIT_ERRORS
        print(out)
        return EXIT_OK
    try:
        sys.stdout.write(from_json_text(text))
    except FlatError as e:
        print(f"lilo: {args.file}: {e}", file=sys.stderr)
        return EXIT_ERRORS
    return EXIT_OK


def cmd_prompt(args: argparse.Namespace) -> int:
    from .prompt import build_prompt

    scene, library, code = _world(args, need_scene=True)
    if code:
        return code
    image_note = None
    if args.image is not None:
        image_note = _scene_image(args.scene, args.image)
        if image_note is None:
            return EXIT_USAGE
    text = build_prompt(args.task, scene, library, shots=args.shots)
    if image_note:
        text += image_note + "\n"
    sys.stdout.write(text)
    return EXIT_OK


def _scene_image(scene: Path, out: Path) -> str | None:
    """Render the scene with names marked through the ``lilo.scene_image`` entry point (the runtime);
    the line for the prompt, or None after saying why not."""
    from importlib.metadata import entry_points

    found = list(entry_points(group="lilo.scene_image"))
    if not found:
        print("lilo: --image needs the simulator (the `runtime` package is not installed)", file=sys.stderr)
        return None
    render = found[0].load()
    marked = render(scene, out)
    print(f"wrote {out} ({len(marked)} objects marked)", file=sys.stderr)
    return (
        f"The image `{out.name}` shows the scene from the camera facing the robot, each object's name"
        f" written where it stands ({', '.join(marked)})."
    )


def cmd_plan(args: argparse.Namespace) -> int:
    """``lilo plan``: ask a chat endpoint for a program, check and repair it, feed errors back."""
    import json

    from .loop import ChatClient, ServerError, plan

    scene, library, code = _world(args, need_scene=True)
    if code:
        return code
    if args.rounds < 1:
        print("lilo: --rounds must be at least 1", file=sys.stderr)
        return EXIT_USAGE
    client = ChatClient(args.llm, model=args.model, timeout_s=args.timeout)
    try:
        trace = plan(
            args.task, scene, library, client, rounds=args.rounds, constrain=args.constrain, shots=args.shots
        )
    except ServerError as e:
        print(f"lilo: {e}", file=sys.stderr)
        return EXIT_SERVER
    if args.json:
        out = {
            "task": trace.task,
            "ok": trace.ok,
            "program": trace.program,
            "rounds": [r.to_json() for r in trace.rounds],
        }
        print(json.dumps(out, indent=2, ensure_ascii=False))
    else:
        for r in trace.rounds:
            res = r.result
            state = "ok" if res.ok else f"{sum(d.is_error for d in res.diagnostics)} error(s)"
            print(
                f"round {r.round} ({r.constraint}): {res.how}, {len(res.changes)} change(s), "
                f"{len(res.left_out)} left out, {state}",
                file=sys.stderr,
            )
            for c in res.changes:
                print(f"  {c.fix}: {c.message} (reply {c.reply_start}..{c.reply_end})", file=sys.stderr)
            for d in res.left_out:
                print(f"  left out: {d.message} (reply {d.line}:{d.column})", file=sys.stderr)
        sys.stdout.write(trace.program if trace.program.endswith("\n") else trace.program + "\n")
    return EXIT_OK if trace.ok else EXIT_ERRORS


def planner_schema_for(args: argparse.Namespace) -> int:
    """``lilo schema --planner [--scene PATH] [--skills PATH]``: the flat schema, vocabularies closed
    to the library (and the scene's object references) when either is given."""
    import json

    from .flat import planner_schema
    from .schema import specialise_schema

    schema = planner_schema()
    if args.scene is not None or args.skills is not None:
        scene, library, code = _world(args, need_scene=False)
        if code:
            return code
        schema = specialise_schema(schema, library, scene)
    print(json.dumps(schema, indent=2, ensure_ascii=False))
    return EXIT_OK


def add_commands(sub: Any) -> None:
    """Add ``grammar``, ``convert`` and ``prompt`` to the ``lilo`` subcommands."""
    p = sub.add_parser("grammar", help="print the grammar for constrained decoding (Lark or GBNF)")
    p.add_argument("--format", choices=("lark", "gbnf"), default="lark")
    p.add_argument("--scene", type=Path, metavar="PATH", help="specialise to this scene manifest")
    p.add_argument("--skills", type=Path, metavar="PATH", help="specialise to this skill library")
    p.add_argument(
        "--free-hand",
        action="store_true",
        help="do not encode the hand rules (any chain of calls; pick/place pairing left to the checker)",
    )
    p.set_defaults(func=cmd_grammar)

    p = sub.add_parser("convert", help="convert between program text and the flat planner JSON")
    p.add_argument("file", metavar="FILE")
    p.add_argument("--to", choices=("json", "lilo"), required=True, help="what to convert to")
    p.set_defaults(func=cmd_convert)

    p = sub.add_parser("prompt", help="print a planner prompt for a task in a scene")
    p.add_argument("--scene", type=Path, metavar="PATH", required=True, help="scene manifest")
    p.add_argument("--skills", type=Path, metavar="PATH", help="skill library (default: libero)")
    p.add_argument("--task", required=True, help="the task, in words")
    p.add_argument("--shots", type=int, default=2, help="example programs to include (default 2)")
    p.add_argument(
        "--image",
        type=Path,
        metavar="PNG",
        help="also render the scene with each object's name marked (needs the simulator, `runtime`)",
    )
    p.set_defaults(func=cmd_prompt)

    p = sub.add_parser(
        "plan", help="ask an LLM (OpenAI-compatible chat endpoint) for a program, check, repair"
    )
    p.add_argument("--task", required=True, help="the task, in words")
    p.add_argument("--scene", type=Path, metavar="PATH", required=True, help="scene manifest")
    p.add_argument("--skills", type=Path, metavar="PATH", help="skill library (default: libero)")
    p.add_argument("--llm", required=True, metavar="URL", help="the server, e.g. http://127.0.0.1:8080")
    p.add_argument("--model", default="lilo-planner", help="the `model` field of each request")
    p.add_argument("--rounds", type=int, default=3, help="requests at most, the first included (default 3)")
    p.add_argument("--constrain", choices=("auto", "gbnf", "json", "none"), default="auto")
    p.add_argument("--shots", type=int, default=2, help="example programs in the prompt (default 2)")
    p.add_argument("--timeout", type=float, default=120.0, metavar="S", help="seconds per request")
    p.add_argument("--json", action="store_true", help="print the trace of every round as JSON")
    p.set_defaults(func=cmd_plan)
