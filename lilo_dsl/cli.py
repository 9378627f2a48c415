"""The ``lilo`` command line: ``check``, ``fmt``, ``parse`` and ``schema`` here; ``run`` and the other
runtime commands register through the ``lilo.commands`` entry points, so the language never imports
the runtime. Exit codes: 0 ok, 1 the program has errors, 2 bad usage or a missing file (LANGUAGE.md §6)."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .errors import LiloError
from .textio import read_text, write_text_atomic

BUILTIN = ("check", "fmt", "parse", "schema", "grammar", "convert", "prompt", "plan", "lsp")
EXIT_OK, EXIT_ERRORS, EXIT_USAGE = 0, 1, 2


def _err(message: str) -> None:
    print(f"lilo: {message}", file=sys.stderr)


def cmd_check(args: argparse.Namespace) -> int:
    from .check import check_file
    from .diagnostics import render_json, render_text, summary_line
    from .worlds import Worlds

    worlds = Worlds()
    all_diags = []
    missing = False
    sources: dict[str, str] = {}
    for name in args.files:
        if args.fix:
            _fix(Path(name), args, worlds)
        result = check_file(Path(name), worlds=worlds, scene_path=args.scene, skills_path=args.skills)
        sources[result.file] = result.text
        all_diags.extend(result.diagnostics)
        missing |= any(d.code == "E001" for d in result.diagnostics)
        if not args.json:
            if result.diagnostics:
                print(render_text(result.diagnostics, sources), file=sys.stderr, end="")
            if result.ok:
                n = len(result.plan.steps) if result.plan else 0
                note = f" ({summary_line(result.diagnostics)})" if result.diagnostics else ""
                print(f"ok: {result.file}: {n} step{'s' if n != 1 else ''}{note}")
    if args.json:
        print(render_json(all_diags))
    elif any(d.is_error for d in all_diags):
        print(f"lilo check: {summary_line(all_diags)}", file=sys.stderr)
    if missing:
        return EXIT_USAGE
    return EXIT_ERRORS if any(d.is_error for d in all_diags) else EXIT_OK


def _fix(path: Path, args: argparse.Namespace, worlds: Any) -> None:
    """Apply the safe fixes to ``path`` in place and say what changed (stderr)."""
    from .planner.repair import repair

    try:
        text = read_text(path)
    except (OSError, UnicodeDecodeError):
        return  # check_file reports it
    result = repair(
        text, scene=args.scene, library=args.skills, base_dir=path.parent, file=str(path), worlds=worlds
    )
    if result.text != text:
        write_text_atomic(path, result.text)
    for c in result.changes:
        print(f"fixed: {path}:{c.line}:{c.column}: {c.code}: {c.message} ({c.why})", file=sys.stderr)


def _read(name: str) -> str | None:
    try:
        return read_text(Path(name))
    except (OSError, UnicodeDecodeError) as e:
        _err(f"cannot read `{name}`: {getattr(e, 'strerror', None) or e}")
        return None


def cmd_fmt(args: argparse.Namespace) -> int:
    from .diagnostics import render_text
    from .fmt import format_program
    from .parser import parse

    text = _read(args.file)
    if text is None:
        return EXIT_USAGE
    parsed = parse(text, args.file)
    if parsed.program is None:
        print(render_text(parsed.diagnostics, {args.file: text}), file=sys.stderr, end="")
        return EXIT_ERRORS
    out = format_program(parsed.program, parsed.comments)
    if args.check:
        if out != text:
            _err(f"{args.file} is not formatted (run `lilo fmt --write {args.file}`)")
            return EXIT_ERRORS
        return EXIT_OK
    if args.write:
        if out != text:
            try:
                write_text_atomic(Path(args.file), out)
            except OSError as e:
                _err(f"cannot write `{args.file}`: {e.strerror or e}")
                return EXIT_USAGE
        return EXIT_OK
    sys.stdout.write(out)
    return EXIT_OK


def cmd_parse(args: argparse.Namespace) -> int:
    from .diagnostics import render_json, render_text
    from .export import program_json
    from .parser import parse

    text = _read(args.file)
    if text is None:
        return EXIT_USAGE
    parsed = parse(text, args.file)
    if parsed.program is None:
        if args.json:
            print(render_json(parsed.diagnostics))
        else:
            print(render_text(parsed.diagnostics, {args.file: text}), file=sys.stderr, end="")
        return EXIT_ERRORS
    print(json.dumps(program_json(parsed.program, parsed.source), indent=2, ensure_ascii=False))
    return EXIT_OK


def cmd_schema(args: argparse.Namespace) -> int:
    if args.planner:
        from .planner.commands import planner_schema_for

        return planner_schema_for(args)
    if args.scene is not None or args.skills is not None:
        _err("--scene and --skills need --planner")
        return EXIT_USAGE
    from .export import ast_schema

    print(json.dumps(ast_schema(), indent=2))
    return EXIT_OK


def cmd_lsp(args: argparse.Namespace) -> int:
    try:
        import pygls  # noqa: F401
    except ImportError:
        _err("`lilo lsp` needs pygls: install it with `pip install 'lilo[lsp]'` (or 'pygls>=2,<3')")
        return EXIT_USAGE
    from .lsp.server import serve

    serve()
    return EXIT_OK


def _builtin(sub: Any) -> None:
    p = sub.add_parser("check", help="check programs against their scenes and skill libraries")
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("--scene", type=Path, metavar="PATH", help="scene manifest (wins over the `scene` header)")
    p.add_argument(
        "--skills", type=Path, metavar="PATH", help="skill library (wins over the `skills` header)"
    )
    p.add_argument("--json", action="store_true", help="machine-readable diagnostics on stdout")
    p.add_argument(
        "--fix", action="store_true", help="apply the safe fixes in place first (see docs/planners.md)"
    )
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("fmt", help="print a program in canonical form")
    p.add_argument("file", metavar="FILE")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true", help="exit 1 when the file is not formatted")
    mode.add_argument("--write", action="store_true", help="rewrite the file in place")
    p.set_defaults(func=cmd_fmt)

    p = sub.add_parser("parse", help="print the typed AST as JSON")
    p.add_argument("file", metavar="FILE")
    p.add_argument("--json", action="store_true", help="JSON output (the default)")
    p.set_defaults(func=cmd_parse)

    p = sub.add_parser("schema", help="print the JSON Schema of the AST")
    p.add_argument("--planner", action="store_true", help="the flat schema for JSON-mode planners instead")
    p.add_argument("--scene", type=Path, metavar="PATH", help="with --planner: object names as enums")
    p.add_argument("--skills", type=Path, metavar="PATH", help="with --planner: skill names as enums")
    p.set_defaults(func=cmd_schema)

    p = sub.add_parser("lsp", help="run the language server on stdin/stdout (for editors)")
    p.set_defaults(func=cmd_lsp)

    from .planner.commands import add_commands

    add_commands(sub)


def _plugins(sub: Any, only: str | None) -> None:
    from importlib.metadata import entry_points

    for ep in entry_points(group="lilo.commands"):
        if only is not None and ep.name != only:
            continue
        register: Callable[[Any], None] = ep.load()
        register(sub)


def build_parser(command: str | None) -> argparse.ArgumentParser:
    """The argument parser; runtime commands are loaded only when ``command`` may need them."""
    parser = argparse.ArgumentParser(
        prog="lilo", description="LiLo: task programs for long-horizon manipulation"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    _builtin(sub)
    if command not in BUILTIN:
        _plugins(sub, command if command and not command.startswith("-") else None)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``lilo`` console script."""
    argv = list(sys.argv[1:] if argv is None else argv)
    command = argv[0] if argv else None
    parser = build_parser(command)
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    try:
        code: int = args.func(args)
    except LiloError as e:
        _err(str(e))
        return EXIT_USAGE
    except KeyboardInterrupt:
        _err("interrupted")
        return 130
    except BrokenPipeError:
        return EXIT_OK
    return code


if __name__ == "__main__":
    raise SystemExit(main())
