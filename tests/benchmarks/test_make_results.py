"""benchmarks/make_results.py: Table 1 on the development and the held-out seed side by side, task success
as the headline, and the sections other benchmarks write into results.md kept."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[2]


def _module() -> ModuleType:
    spec = importlib.util.spec_from_file_location("make_results", ROOT / "benchmarks" / "make_results.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_only_the_generated_block_is_rewritten() -> None:
    mr = _module()
    fresh = mr.merge_into(None, "# Results\nv1")
    assert fresh.startswith(mr.BEGIN) and "v1" in fresh and mr.END in fresh and mr.OTHERS in fresh
    theirs = fresh + "\n## Coverage\n\nbench_coverage.py wrote this.\n"
    again = mr.merge_into("intro\n" + theirs, "# Results\nv2")
    assert "v2" in again and "v1" not in again
    assert again.startswith("intro\n") and again.endswith("## Coverage\n\nbench_coverage.py wrote this.\n")
    # A file from before the markers: everything after OTHERS is kept.
    old = "# Results\nold table\n\n" + mr.OTHERS + "\n## Zero-shot\n\nkept\n"
    merged = mr.merge_into(old, "# Results\nv3")
    assert "old table" not in merged and merged.endswith(mr.OTHERS + "\n## Zero-shot\n\nkept\n")
    # A file without any marker: its own old sections go, a section another benchmark appended stays.
    bare = "# Results\nold\n\n## The goal at the end\n\nold goal\n\n## Coverage\n\ntheirs\n"
    merged = mr.merge_into(bare, "# Results\nv4")
    assert "old goal" not in merged and merged.endswith(mr.OTHERS + "\n\n## Coverage\n\ntheirs\n")


def _records(path: Path, goal_of_t1: bool) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = [
        {
            "task": "T1",
            "trial": 0,
            "config": "c",
            "sr": 1,
            "ap": 1.0,
            "goal": goal_of_t1,
            "result": "success",
        },
        {"task": "T13", "trial": 0, "config": "c", "sr": 0, "ap": 0.5, "goal": False, "result": "failure"},
    ]
    path.write_text("".join(json.dumps(r) + "\n" for r in rows), encoding="utf-8")


def test_results_show_both_seed_sets_with_task_success_and_keep_other_sections(tmp_path: Path) -> None:
    mr = _module()
    runs, out = tmp_path / "runs", tmp_path / "results.md"
    _records(runs / "embedded" / "results.jsonl", goal_of_t1=True)
    _records(runs / "heldout_embedded" / "results.jsonl", goal_of_t1=False)
    out.write_text(mr.merge_into(None, "placeholder") + "\n## Coverage\n\nkept\n", encoding="utf-8")
    done = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "make_results.py"), str(runs), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    text = out.read_text(encoding="utf-8")
    assert text.endswith("## Coverage\n\nkept\n") and "placeholder" not in text
    assert f"--seed {mr.HELDOUT_SEED}" in text and "--seed 0 " in text
    dev_row = next(line for line in text.splitlines() if line.startswith("| **clean · development seed 0**"))
    held_row = next(line for line in text.splitlines() if line.startswith("| **clean · held-out seed"))
    # T1 (S1 original) succeeded in every step in both; its goal held only on the development seed.
    assert dev_row.split("|")[2].strip() == "100 / 100" and held_row.split("|")[2].strip() == "0 / 100"
    assert "What compares with the paper and what does not" in text


def test_table1_sh_and_make_results_name_the_same_held_out_seed() -> None:
    script = (ROOT / "benchmarks" / "table1.sh").read_text(encoding="utf-8")
    assert f"HELDOUT_SEED={_module().HELDOUT_SEED}\n" in script
