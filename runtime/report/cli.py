"""``lilo report TRACE.jsonl [-o report.html]``, and the report that ``lilo run --report`` writes.
Registered through the ``lilo.commands`` entry point; imports nothing heavy (no simulator, no torch).

Exit codes: 0 written, 2 a bad or unreadable trace, recording or output path (a located message).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

EXIT_OK, EXIT_USAGE = 0, 2


def register(sub: Any) -> None:
    """Add the ``report`` subcommand."""
    p = sub.add_parser("report", help="render a run's trace (lilo run --trace) as one HTML page")
    p.add_argument("trace", type=Path, metavar="TRACE.jsonl")
    p.add_argument("-o", "--out", type=Path, metavar="PATH", help="the HTML file (default: TRACE with .html)")
    p.add_argument(
        "--program", type=Path, metavar="FILE", help="the program's text (default: the file the trace names)"
    )
    p.add_argument(
        "--frames", type=Path, metavar="REC", help="a --record GIF or MP4 of the run to show frames of"
    )
    p.set_defaults(func=report_command)


def _err(message: str) -> None:
    print(f"lilo report: {message}", file=sys.stderr)


def program_text(path: Path | None) -> str | None:
    """The program's text, or None when there is no such readable file."""
    if path is None:
        return None
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None


def write_html(path: Path, html: str) -> None:
    """Write ``html`` to ``path`` so that a crash leaves the old file or the new one, never half."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent if str(path.parent) else ".")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(html)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)  # mkstemp makes it private; a report is an ordinary file
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def report_command(args: argparse.Namespace) -> int:
    """Handle ``lilo report``."""
    from runtime.report.frames import sample_frames
    from runtime.report.html import render_report
    from runtime.report.load import TraceError, load_trace

    try:
        records = load_trace(args.trace)
        frames = None
        if args.frames is not None:
            sampled, total = sample_frames(args.frames)
            frames = (sampled, total, str(args.frames))
    except TraceError as e:
        _err(str(e))
        return EXIT_USAGE
    named = (records.summary or {}).get("file") or (records.events[0].get("file") if records.events else None)
    program = program_text(args.program or (Path(named) if named else None))
    if args.program is not None and program is None:
        _err(f"cannot read the program `{args.program}`")
        return EXIT_USAGE
    out = args.out or args.trace.with_suffix(".html")
    try:
        write_html(out, render_report(records, program, frames=frames))
    except OSError as e:
        _err(f"cannot write `{out}`: {e.strerror or e}")
        return EXIT_USAGE
    print(f"wrote {out}")
    return EXIT_OK
