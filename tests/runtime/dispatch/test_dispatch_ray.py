"""The Ray backend on a local Ray instance (loopback only, two CPUs): the same records as the local
backend, a worker killed mid-episode retried and recorded once, an episode lost past its retries kept
out of the done set and rerun, and a killed driver taking every Ray process with it."""

from __future__ import annotations

import importlib.util
import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from functools import partial
from pathlib import Path

import pytest

from runtime.bench.episode import run_episode
from runtime.bench.results import Record, ResultsFile, episode_key
from runtime.bench.runner import EpisodeSpec, comparable, plan_episodes, run_all
from runtime.bench.table import benchmark_tasks
from runtime.dispatch.local import LocalPool

ROOT = Path(__file__).resolve().parents[3]

pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("ray") is None, reason="ray is not installed (pip install -e '.[ray]')"
)


@pytest.fixture(scope="module")
def ray_backend() -> Iterator[object]:
    from runtime.dispatch.ray_cluster import RayBackend

    backend = RayBackend(num_cpus=2, max_retries=2)
    import ray

    # The episode functions below live in this test module, which Ray's workers cannot import.
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    try:
        yield backend
    finally:
        backend.close()
        ray.cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


def _specs(tasks: tuple[str, ...], trials: int, world: str, policy: str = "embedded") -> list[EpisodeSpec]:
    known = benchmark_tasks()
    return plan_episodes([(t, known[t].file) for t in tasks], trials, 0, world, policy, None)


def _by_key(records: list[Record]) -> dict[tuple[str, int, str], Record]:
    out: dict[tuple[str, int, str], Record] = {}
    for r in records:
        assert episode_key(r) not in out, f"{episode_key(r)} recorded twice"
        out[episode_key(r)] = comparable(r)
    return out


def _local(specs: list[EpisodeSpec], path: Path) -> dict[tuple[str, int, str], Record]:
    run_all(specs, ResultsFile(path), run_episode, backend=LocalPool(1))
    return _by_key(list(ResultsFile(path).records()))


def test_the_local_instance_talks_on_loopback_only(ray_backend: object) -> None:
    import ray

    assert {n["NodeManagerAddress"] for n in ray.nodes()} == {"127.0.0.1"}


def test_ray_records_equal_local_records_and_a_rerun_resumes(ray_backend: object, tmp_path: Path) -> None:
    from runtime.dispatch.ray_cluster import RayBackend

    assert isinstance(ray_backend, RayBackend)
    specs = _specs(("T1", "T3", "T13", "T19"), 2, "symbolic")
    results = ResultsFile(tmp_path / "ray.jsonl")
    run_all(specs[:3], results, run_episode, backend=ray_backend)  # a run stopped after three
    before = (tmp_path / "ray.jsonl").read_text()
    run_all(specs, results, run_episode, backend=ray_backend)
    assert (tmp_path / "ray.jsonl").read_text().startswith(before)
    ray_records = _by_key(list(results.records()))
    assert len(ray_records) == len(specs)
    assert ray_records == _local(specs, tmp_path / "local.jsonl")


@pytest.mark.sim
def test_ray_records_equal_local_records_in_the_simulator(ray_backend: object, tmp_path: Path) -> None:
    """The same seeds give the same decisions, outcomes and metrics in a Ray worker as here."""
    from runtime.dispatch.ray_cluster import RayBackend

    assert isinstance(ray_backend, RayBackend)
    specs = _specs(("T1",), 2, "sim", policy="embedded:noisy-80")
    run_all(specs, ResultsFile(tmp_path / "ray.jsonl"), run_episode, backend=ray_backend)
    ray_records = _by_key(list(ResultsFile(tmp_path / "ray.jsonl").records()))
    assert all("error" not in r for r in ray_records.values())
    assert ray_records == _local(specs, tmp_path / "local.jsonl")


def _hangs_first_time(marks: str, spec: EpisodeSpec) -> Record:
    """An episode whose first attempt hangs (until it is killed); a later attempt runs it."""
    mark = Path(marks) / f"{spec.task}-{spec.trial}.pid"
    if not mark.exists():
        mark.write_text(str(os.getpid()))
        time.sleep(120)
        raise AssertionError("the hanging attempt was never killed")
    return run_episode(spec)


def _kill_each_hung_attempt(marks: Path, expected: int, killed: list[int]) -> None:
    deadline = time.monotonic() + 120
    while len(killed) < expected and time.monotonic() < deadline:
        for mark in marks.glob("*.pid"):
            pid = int(mark.read_text() or 0)
            if pid and pid not in killed:
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
        time.sleep(0.1)


def test_a_worker_killed_mid_episode_is_retried_and_recorded_once(
    ray_backend: object, tmp_path: Path
) -> None:
    from runtime.dispatch.ray_cluster import RayBackend

    assert isinstance(ray_backend, RayBackend)
    specs = _specs(("T1", "T13"), 1, "symbolic")
    marks = tmp_path / "marks"
    marks.mkdir()
    killed: list[int] = []
    killer = threading.Thread(target=_kill_each_hung_attempt, args=(marks, len(specs), killed))
    killer.start()
    try:
        fn = partial(_hangs_first_time, str(marks))
        run_all(specs, ResultsFile(tmp_path / "ray.jsonl"), fn, backend=ray_backend)
    finally:
        killer.join(150)
    assert len(killed) == len(specs), "every episode's first worker should have been killed"
    lines = (tmp_path / "ray.jsonl").read_text().splitlines()
    assert len(lines) == len(specs)
    ray_records = _by_key([json.loads(line) for line in lines])
    assert all("error" not in r for r in ray_records.values())
    assert ray_records == _local(specs, tmp_path / "local.jsonl")


def _always_killed(spec: EpisodeSpec) -> Record:
    os.kill(os.getpid(), signal.SIGKILL)
    raise AssertionError("unreachable")


def test_an_episode_lost_past_its_retries_is_broken_once_then_rerun(
    ray_backend: object, tmp_path: Path
) -> None:
    from runtime.dispatch.ray_cluster import RayBackend

    one_retry = RayBackend(max_retries=1)  # shares the module's instance, leaves it running
    specs = _specs(("T1", "T13"), 1, "symbolic")
    results = ResultsFile(tmp_path / "ray.jsonl")
    first = run_all(specs, results, _always_killed, backend=one_retry)
    assert len(first) == len(specs) and all(r["error"].startswith("lost: ") for r in first)
    assert all((r["result"], r["reason"], r["sr"]) == ("failure", "world", 0) for r in first)
    assert len(list(results.records())) == len(specs) and results.done() == {}
    second = run_all(specs, results, run_episode, backend=one_retry)
    assert all("error" not in r for r in second) and len(results.done()) == len(specs)


DRIVER = """
import os, sys, time
from functools import partial
from pathlib import Path
from runtime.bench.results import ResultsFile
from runtime.bench.runner import plan_episodes, run_all
from runtime.dispatch.ray_cluster import RayBackend

def hang(pid_file, spec):
    Path(pid_file).write_text(str(os.getpid()))
    time.sleep(300)

backend = RayBackend(num_cpus=1)
specs = plan_episodes([("T1", Path(sys.argv[2]))], 1, 0, "symbolic", "embedded", None)
run_all(specs, ResultsFile(Path(sys.argv[3])), partial(hang, sys.argv[1]), backend=backend)
"""


def _descendants(pid: int) -> set[int]:
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    out, todo = set(), [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            out.add(child)
            todo.append(child)
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def _left(pids: set[int], within_s: float) -> list[int]:
    deadline = time.monotonic() + within_s
    while any(_alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.5)
    return sorted(p for p in pids if _alive(p))


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads the process tree from /proc (Linux)")
def test_a_killed_driver_leaves_no_ray_process_running(tmp_path: Path) -> None:
    """SIGKILL the driver mid-episode: the episode's worker, the raylet and the GCS end at once; Ray's
    two agent processes end by themselves about a minute later (they first try to tell the dead GCS
    that their raylet died, with a 60 s timeout)."""
    pid_file = tmp_path / "worker.pid"
    task = benchmark_tasks()["T1"].file
    driver = subprocess.Popen(
        [sys.executable, "-c", DRIVER, str(pid_file), str(task), str(tmp_path / "r.jsonl")],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    ray_processes: set[int] = set()
    try:
        deadline = time.monotonic() + 120
        while not pid_file.exists() and time.monotonic() < deadline and driver.poll() is None:
            time.sleep(0.2)
        assert pid_file.exists(), "the episode never started in a Ray worker"
        time.sleep(0.2)
        worker = int(pid_file.read_text())
        ray_processes = _descendants(driver.pid)
        core = {p for p in ray_processes if "gcs_server" in _cmdline(p) or "raylet/raylet" in _cmdline(p)}
        assert worker in ray_processes and len(core) == 2
    finally:
        driver.kill()
        driver.wait(30)
    try:
        assert _left(core | {worker}, within_s=20) == []
        assert _left(ray_processes, within_s=120) == []
    finally:
        for pid in ray_processes:  # never leave them to the tests after this one
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)


def test_lilo_bench_backend_ray_writes_the_records_and_the_table(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    args = [sys.executable, "-m", "lilo_dsl.cli", "bench", "T1", "T13", "--world", "symbolic"]
    args += ["--backend", "ray", "--workers", "1", "--out", str(out)]
    done = subprocess.run([*args, "--trials", "2"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "4/4 finished" in done.stdout and "0 broken" in done.stdout
    records = list(ResultsFile(out / "results.jsonl").records())
    assert sorted((r["task"], r["trial"]) for r in records) == [("T1", 0), ("T1", 1), ("T13", 0), ("T13", 1)]
    assert "| **embedded** (lilo) |" in (out / "table1.md").read_text()


def test_an_address_where_nothing_listens_is_an_error_not_a_hang(tmp_path: Path) -> None:
    import socket

    with socket.socket() as s:  # a loopback port that was free a moment ago
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    args = ["bench", "T1", "--world", "symbolic", "--backend", "ray", "--address", f"127.0.0.1:{port}"]
    done = subprocess.run(
        [sys.executable, "-m", "lilo_dsl.cli", *args, "--out", str(tmp_path / "b")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2
    assert f"cannot reach the Ray cluster at `127.0.0.1:{port}`" in done.stderr


def _quick_or_hang(pid_file: str, job: int) -> int:
    if job == 1:
        Path(pid_file).write_text(str(os.getpid()))
        time.sleep(120)
    return job


def test_closing_the_results_early_cancels_the_tasks_in_flight(ray_backend: object, tmp_path: Path) -> None:
    """What Ctrl-C does to a run: the task still running is cancelled and its worker ends."""
    from runtime.dispatch.ray_cluster import RayBackend

    assert isinstance(ray_backend, RayBackend)
    pid_file = tmp_path / "hanging.pid"
    results = ray_backend.map_unordered(partial(_quick_or_hang, str(pid_file)), [0, 1], lambda j, why: -1)
    assert next(results) == 0
    deadline = time.monotonic() + 60
    while not pid_file.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(0.2)
    worker = int(pid_file.read_text())
    results.close()
    assert ray_backend.running == 0
    assert _left({worker}, within_s=20) == []
