"""The results file of a bench run: one JSON line per finished episode, appended and synced at once,
so a killed run loses nothing it finished and a rerun resumes where it stopped.

A record with an ``error`` is a *broken* episode (the episode crashed, or its world or policy server
broke): it is kept for the record, but it is not done (a rerun runs it again) and it is no sample of
the policy's success (the table leaves it out)."""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from lilo_dsl.errors import LiloError

Record = dict[str, Any]

MAX_LINE_BYTES = 4 * 2**20
"""Longest record line read (a record is a few kilobytes)."""


class ResultsError(LiloError):
    """The results file cannot be read as records (a corrupt line before its last)."""


def episode_key(record: Record) -> tuple[str, int, str]:
    """What identifies an episode: task, trial and configuration."""
    return (str(record["task"]), int(record["trial"]), str(record["config"]))


class ResultsFile:
    """Append-only JSON-lines episode results."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def records(self) -> Iterator[Record]:
        """Every record; a torn last line (a run killed mid-write, no newline at its end) is skipped.

        Raises:
            ResultsError: a line before the last is not a record; the message names the line and how
                to recover.
        """
        if not self.path.exists():
            return
        with self.path.open("rb") as f:
            number = 0
            while True:
                raw = f.readline(MAX_LINE_BYTES + 1)
                if not raw:
                    return
                number += 1
                torn = not raw.endswith(b"\n")
                if torn and len(raw) <= MAX_LINE_BYTES:
                    return  # the last line, cut short; repair_tail removes it
                record = self._record(raw, number)
                if record is not None:
                    yield record

    def _record(self, raw: bytes, number: int) -> Record | None:
        if len(raw) > MAX_LINE_BYTES:
            problem = f"longer than {MAX_LINE_BYTES} bytes"
        elif not raw.strip():
            return None
        else:
            try:
                record = json.loads(raw)
            except (json.JSONDecodeError, UnicodeDecodeError, RecursionError) as e:
                problem = f"not JSON ({e})"
            else:
                if isinstance(record, dict) and {"task", "trial", "config"} <= record.keys():
                    return record
                problem = "not an episode record (a JSON object with task, trial and config)"
        raise ResultsError(
            f"{self.path}:{number}: {problem}. To recover, delete that line (its episode is run again "
            f"on the next run) or move the file aside to start over"
        )

    def done(self) -> dict[tuple[str, int, str], Record]:
        """Finished episodes by key (the first record of a key wins); a broken episode (its record has
        an ``error``) is not done, so a rerun tries it again.

        Raises:
            ResultsError: as :meth:`records`.
        """
        out: dict[tuple[str, int, str], Record] = {}
        for r in self.records():
            if "error" not in r:
                out.setdefault(episode_key(r), r)
        return out

    def repair_tail(self) -> None:
        """Cut a torn last line so that the next append starts on a line of its own."""
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):
            cut = data.rfind(b"\n") + 1
            with self.path.open("r+b") as f:
                f.truncate(cut)

    def append(self, record: Record) -> None:
        """Append one record and push it to disk before returning."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        line = json.dumps(record, sort_keys=True) + "\n"
        with self.path.open("a", encoding="utf-8") as f:
            f.write(line)
            f.flush()
            os.fsync(f.fileno())
