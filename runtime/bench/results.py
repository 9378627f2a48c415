"""The results file of a bench run: one JSON line per finished episode, appended and synced at once,
so a killed run loses nothing it finished and a rerun resumes where it stopped."""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

Record = dict[str, Any]


def episode_key(record: Record) -> tuple[str, int, str]:
    """What identifies an episode: task, trial and configuration."""
    return (str(record["task"]), int(record["trial"]), str(record["config"]))


class ResultsFile:
    """Append-only JSON-lines episode results."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def records(self) -> Iterator[Record]:
        """Every complete record; a torn last line (a run killed mid-write) is skipped."""
        if not self.path.exists():
            return
        with self.path.open(encoding="utf-8") as f:
            for line in f:
                line = line.strip()
                if not line:
                    continue
                try:
                    record = json.loads(line)
                except json.JSONDecodeError:
                    continue
                if isinstance(record, dict) and {"task", "trial", "config"} <= record.keys():
                    yield record

    def done(self) -> dict[tuple[str, int, str], Record]:
        """Finished episodes by key (the first record of a key wins); an episode that crashed (its
        record has an ``error``) is not done, so a rerun tries it again."""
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
