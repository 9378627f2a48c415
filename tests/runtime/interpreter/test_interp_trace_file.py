"""The trace file is written event by event: a run killed midway keeps every event before the kill."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SCENE = Path(__file__).parent / "scenes" / "kitchen.yaml"
SCRIPT = """
import sys, time
from pathlib import Path
from lilo_dsl.check import check_text
from runtime.interpreter import Backend, Interpreter
from runtime.interpreter.render import TraceFile
from runtime.symbolic import SymbolicExecutor, symbolic_backend

class StallsAtStep3(SymbolicExecutor):
    def run(self, world, step):
        if step.index == 3:
            print("STALLED", flush=True)
            time.sleep(120)
        return super().run(world, step)

text = "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) -> turn_on(stove_1)"
result = check_text(text, "soup.lilo", scene_path=Path(sys.argv[2]))
backend = symbolic_backend(result.plan, result.scene, result.library)
backend = Backend(backend.world, backend.reacher, StallsAtStep3(result.library))
with TraceFile(Path(sys.argv[1])) as trace_file:
    trace_file.finish(Interpreter(result.plan, backend, listeners=[trace_file]).run())
"""


def test_a_killed_run_keeps_every_event_written_before_the_kill(tmp_path: Path) -> None:
    trace = tmp_path / "killed.jsonl"
    with subprocess.Popen(
        [sys.executable, "-c", SCRIPT, str(trace), str(SCENE)], stdout=subprocess.PIPE, text=True
    ) as proc:
        try:
            assert proc.stdout is not None
            assert proc.stdout.readline().strip() == "STALLED"
        finally:
            proc.kill()
            proc.wait(timeout=30)
    lines = trace.read_text(encoding="utf-8").splitlines()
    records = [json.loads(line) for line in lines]
    assert [(r["kind"], r["step"], r["decision"]) for r in records] == [
        ("event", 1, "next"),
        ("event", 2, "next"),
    ]
    assert records[1]["call"] == "place(alphabet_soup_1, basket_1)" and records[1]["file"] == "soup.lilo"
