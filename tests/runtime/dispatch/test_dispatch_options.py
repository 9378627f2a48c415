"""The backend flags: Ray absent, --address without --backend ray, and the local pool's faults."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from runtime.dispatch import BackendError, open_backend
from runtime.dispatch.local import LocalPool

ROOT = Path(__file__).resolve().parents[3]

# `import ray` fails in the child as it does where Ray is not installed.
WITHOUT_RAY = "import sys; sys.modules['ray'] = None; from lilo_dsl.cli import main; raise SystemExit(main())"


def test_backend_ray_without_ray_says_how_to_install_it(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    args = ["bench", "T1", "--world", "symbolic", "--backend", "ray", "--out", str(out)]
    done = subprocess.run(
        [sys.executable, "-c", WITHOUT_RAY, *args], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 2, done.stderr
    assert "pip install -e '.[ray]'" in done.stderr
    assert "Traceback" not in done.stderr
    assert not (out / "results.jsonl").exists()


def test_address_needs_the_ray_backend(tmp_path: Path) -> None:
    args = ["bench", "T1", "--world", "symbolic", "--address", "auto", "--out", str(tmp_path / "b")]
    done = subprocess.run(
        [sys.executable, "-m", "lilo_dsl.cli", *args], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 2
    assert "--address names a Ray cluster; it needs --backend ray" in done.stderr


def test_open_backend_refuses_zero_workers() -> None:
    with pytest.raises(BackendError, match="--workers must be at least 1"), open_backend("local", workers=0):
        pass


def _ok_or_die(x: int) -> tuple[int, str]:
    if x == 3:
        os.kill(os.getpid(), signal.SIGKILL)
    return (x, "ok")


def _lost(x: int, why: str) -> tuple[int, str]:
    return (x, "lost")


def test_a_dead_local_worker_loses_its_jobs_and_the_rest_still_run() -> None:
    """The pool breaks with the worker: the jobs then in flight are lost (once each), the rest run."""
    jobs = list(range(10))
    results = list(LocalPool(2).map_unordered(_ok_or_die, jobs, _lost))
    assert sorted(x for x, _ in results) == jobs
    assert (3, "lost") in results
    # Only the jobs in flight when the break is seen are lost: at most four (two per worker). Which ones
    # depends on how far the live worker got before the pool noticed (a quiet machine lost 3-6, a loaded
    # one 9 too), so the test counts them; a new pool ran the rest (every job is reported once, above).
    lost = [x for x, outcome in results if outcome == "lost"]
    assert len(lost) <= 4, lost


def test_one_local_worker_runs_in_this_process() -> None:
    pool = LocalPool(1)
    seen: list[int] = []

    def note(x: int) -> tuple[int, str]:
        seen.append(pool.running)
        return (x, "ok")

    assert list(pool.map_unordered(note, [1, 2], _lost)) == [(1, "ok"), (2, "ok")]
    assert seen == [1, 1] and pool.running == 0
