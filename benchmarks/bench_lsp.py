"""Language-server latency per change on T19: the time from sending a ``didChange`` to ``lilo lsp`` over
stdio until its ``publishDiagnostics`` for that version arrives, as an editor sees it.

The edits type a new step at the end of ``tasks/table_org.lilo`` one character at a time (the text
passes through unparsable states, unknown skills and objects, and checks clean again) and then delete
it the same way, as incremental changes. Target (issue 21): at most 20 ms a change (the median).
Run: ``.venv/bin/python benchmarks/bench_lsp.py [--rounds N]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lilo_dsl.lsp.client import StdioClient, uri_of  # noqa: E402

T19 = ROOT / "tasks" / "table_org.lilo"
TYPED = "\n  -> pick(black_bowl_2)\n  -> place(black_bowl_2, basket_1, relation=in) [retries=2]"
TARGET_MS = 20.0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=3, help="type-and-delete rounds (default 3)")
    args = parser.parse_args()
    text = T19.read_text(encoding="utf-8").rstrip("\n")
    lines = text.split("\n")
    end_line, end_char = len(lines) - 1, len(lines[-1])
    client = StdioClient([sys.executable, "-m", "lilo_dsl.cli", "lsp"], cwd=ROOT)
    client.initialize(ROOT)
    uri = uri_of(T19)
    client.notify(
        "textDocument/didOpen",
        {"textDocument": {"uri": uri, "languageId": "lilo", "version": 1, "text": text}},
    )
    client.wait_notification("textDocument/publishDiagnostics")
    version = 1
    latencies_ms: list[float] = []
    codes: set[str] = set()

    def change(range_: dict[str, object], new_text: str) -> list[dict[str, object]]:
        nonlocal version
        version += 1
        wanted = version
        start = time.perf_counter()
        client.notify(
            "textDocument/didChange",
            {
                "textDocument": {"uri": uri, "version": wanted},
                "contentChanges": [{"range": range_, "text": new_text}],
            },
        )
        got = client.wait_notification(
            "textDocument/publishDiagnostics", lambda p: p.get("version") == wanted
        )
        latencies_ms.append((time.perf_counter() - start) * 1000.0)
        codes.update(d["code"] for d in got["diagnostics"])
        return list(got["diagnostics"])

    last: list[dict[str, object]] = []
    for _ in range(args.rounds):
        line, char = end_line, end_char
        typed: list[tuple[int, int, str]] = []
        for ch in TYPED:
            pos = {"line": line, "character": char}
            last = change({"start": pos, "end": pos}, ch)
            typed.append((line, char, ch))
            line, char = (line + 1, 0) if ch == "\n" else (line, char + 1)
        for line, char, ch in reversed(typed):
            after = (
                {"line": line + 1, "character": 0} if ch == "\n" else {"line": line, "character": char + 1}
            )
            last = change({"start": {"line": line, "character": char}, "end": after}, "")
    if last:
        print(f"error: T19 typed and deleted again should check clean, got {last}", file=sys.stderr)
        return 2
    client.close()
    latencies_ms.sort()
    median = statistics.median(latencies_ms)
    p95 = latencies_ms[int(0.95 * (len(latencies_ms) - 1))]
    print(
        f"lilo lsp on T19: {len(latencies_ms)} changes, latency per change (didChange -> publishDiagnostics)"
        f" median {median:.1f} ms, p95 {p95:.1f} ms, max {latencies_ms[-1]:.1f} ms;"
        f" codes seen on the way: {', '.join(sorted(codes)) or 'none'}"
    )
    ok = median <= TARGET_MS
    print(f"target: median at most {TARGET_MS:.0f} ms: {'met' if ok else 'NOT met'}")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
