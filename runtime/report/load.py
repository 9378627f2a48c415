"""Reading a ``--trace`` file back: one JSON object per line, the events then a summary, each line checked
against the shapes :class:`~runtime.interpreter.trace.Event` and :class:`Trace` write; a line that does
not fit is a :class:`TraceError` naming the file, the line and what is wrong."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, get_args

from lilo_dsl.errors import LiloError
from runtime.interpreter.trace import DECISIONS, EventOutcome, Reason, Result

MAX_BYTES = 256 * 1024 * 1024
"""A trace over this size is refused (a 10,000-step program's 50,000 executions come to about 25 MB)."""

_OUTCOMES: tuple[str, ...] = get_args(EventOutcome)
_RESULTS: tuple[str, ...] = get_args(Result)
_REASONS: tuple[str, ...] = get_args(Reason)
_INT = (int,)
_NUM = (int, float)
_STR = (str,)
_OPT_INT = (int, type(None))
_OPT_STR = (str, type(None))
EVENT_FIELDS: dict[str, tuple[type, ...]] = {
    "step": _INT,
    "call": _STR,
    "execution": _INT,
    "outcome": _STR,
    "decision": _STR,
    "goto": _OPT_INT,
}
EVENT_OPTIONAL: dict[str, tuple[type, ...]] = {
    "file": _STR,
    "line": _INT,
    "column": _INT,
    "phase": _OPT_STR,
    "failure": _OPT_STR,
    "message": _STR,
    "released": _OPT_STR,
    "index": _INT,
    "started_s": _NUM,
    "duration_s": _NUM,
    "repair": (bool,),
}
SUMMARY_FIELDS: dict[str, tuple[type, ...]] = {
    "result": _STR,
    "reason": _OPT_STR,
    "steps": _INT,
    "completed": _INT,
}
SUMMARY_OPTIONAL: dict[str, tuple[type, ...]] = {
    "sr": _INT,
    "ap": _NUM,
    "goal": (bool, type(None)),
    "executions": _INT,
    "duration_s": _NUM,
    "message": _STR,
    "file": _STR,
    "task": _OPT_STR,
    "seed": _INT,
    "world": _OPT_STR,
}


class TraceError(LiloError):
    """A trace file that cannot be read or does not fit the trace format; ``line`` is 1-based (0: the
    file as a whole)."""

    def __init__(self, file: str, line: int, message: str) -> None:
        self.file, self.line, self.message = file, line, message
        super().__init__(f"{file}:{line}: {message}" if line else f"{file}: {message}")


@dataclass
class TraceRecords:
    """A trace file's content: the event records in order and the summary (None when the run was cut
    short before writing it)."""

    file: str
    events: list[dict[str, Any]] = field(default_factory=list)
    summary: dict[str, Any] | None = None
    lines: list[int] = field(default_factory=list)
    """The file line of each event, for errors found after reading them all."""


def _check(
    record: dict[str, Any],
    required: dict[str, tuple[type, ...]],
    optional: dict[str, tuple[type, ...]],
    where: tuple[str, int],
) -> None:
    for name, types in (*required.items(), *optional.items()):
        if name not in record:
            if name in required:
                raise TraceError(*where, f"`{record['kind']}` record has no `{name}`")
            continue
        value = record[name]
        bad_bool = isinstance(value, bool) and bool not in types
        if bad_bool or not isinstance(value, types):
            want = " or ".join("null" if t is type(None) else t.__name__ for t in types)
            raise TraceError(*where, f"`{name}` is {json.dumps(value)[:40]}, expected {want}")


def parse_records(text: str, file: str) -> TraceRecords:
    """The records of trace text; raises :class:`TraceError` at the first line that does not fit."""
    out = TraceRecords(file)
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        where = (file, number)
        if out.summary is not None:
            raise TraceError(*where, "a record after the summary (the summary is the last line)")
        try:
            record = json.loads(line)
        except json.JSONDecodeError as e:
            raise TraceError(*where, f"not JSON: {e.msg} (column {e.colno})") from None
        if not isinstance(record, dict):
            raise TraceError(*where, "not a JSON object")
        kind = record.get("kind")
        if kind == "event":
            _check(record, EVENT_FIELDS, EVENT_OPTIONAL, where)
            if record["outcome"] not in _OUTCOMES:
                raise TraceError(*where, f"unknown outcome `{record['outcome']}`")
            if record["decision"] not in DECISIONS:
                raise TraceError(*where, f"unknown decision `{record['decision']}`")
            if record["step"] < 1 or record["execution"] < 1:
                raise TraceError(*where, "`step` and `execution` count from 1")
            out.events.append(record)
            out.lines.append(number)
        elif kind == "summary":
            _check(record, SUMMARY_FIELDS, SUMMARY_OPTIONAL, where)
            if record["result"] not in _RESULTS:
                raise TraceError(*where, f"unknown result `{record['result']}`")
            if record["reason"] is not None and record["reason"] not in _REASONS:
                raise TraceError(*where, f"unknown reason `{record['reason']}`")
            out.summary = record
        else:
            raise TraceError(
                *where, f"not a trace record (`kind` is {json.dumps(kind)}, not event or summary)"
            )
    if not out.events and out.summary is None:
        raise TraceError(file, 0, "the trace is empty (no event and no summary)")
    steps = out.summary["steps"] if out.summary else None
    for number, event in zip(out.lines, out.events, strict=True):
        if steps is not None and event["step"] > steps:
            raise TraceError(file, number, f"step {event['step']} is past the program's {steps} steps")
    return out


def load_trace(path: Path) -> TraceRecords:
    """Read and check a trace file written by ``lilo run --trace``."""
    try:
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise TraceError(str(path), 0, f"the file is {size:,} bytes, over the {MAX_BYTES:,} read")
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as e:
        raise TraceError(str(path), 0, f"not UTF-8 text ({e.reason} at byte {e.start})") from None
    except OSError as e:
        raise TraceError(str(path), 0, f"cannot read it: {e.strerror or e}") from None
    return parse_records(text, str(path))
