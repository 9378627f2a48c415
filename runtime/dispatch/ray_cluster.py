"""The Ray backend: each job is a Ray task, on a Ray instance started here or on an existing cluster.

Faults are Ray's task retries: a task whose worker process dies, or whose node is lost, is run again
(at most ``max_retries`` times); only the attempt that finishes returns a result, so each job yields
exactly once. A job that has used up its retries comes back as ``lost``.
"""

from __future__ import annotations

import logging
import os
import socket
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from runtime.dispatch.base import BackendError

J = TypeVar("J")
R = TypeVar("R")

INSTALL_HINT = "pip install -e '.[ray]'  (or: pip install 'ray>=2.40')"

# A local instance holds only small records in its object store; Ray's default (30% of memory)
# would reserve shared memory for nothing.
LOCAL_OBJECT_STORE_BYTES = 128 * 2**20

# Set before ``ray`` is imported for a local instance: no usage report leaves the machine, and
# every Ray process binds and talks on the loopback address (Ray's single-node mode; otherwise it
# takes the address of the machine's outgoing interface). A value already set wins.
LOCAL_ENV = {"RAY_USAGE_STATS_ENABLED": "0", "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0"}

# ``ray.init`` waits for an unreachable cluster without end (measured: still retrying after 5 min);
# a TCP connect to the head's port first turns that into an error.
CONNECT_TIMEOUT_S = 10.0


def _call(fn: Callable[[Any], Any], job: Any) -> Any:
    return fn(job)


class RayBackend:
    """Jobs as Ray tasks of one CPU each.

    ``address=None`` starts a Ray instance of ``num_cpus`` CPUs on this machine for this process
    alone (``ray.init(address="local")``): its processes are tied to this one (Ray's kernel fate
    sharing on Linux), so they end with it, even when it is killed. An address (``HOST:PORT`` of a
    head node, ``ray://HOST:10001`` for Ray Client, or ``auto``) connects to a running cluster and
    leaves it running at the end; this process's job (its tasks) ends with this process.
    Already connected (``ray.init`` called by the caller): that connection is used and kept.
    """

    name = "ray"

    def __init__(self, *, address: str | None = None, num_cpus: int = 2, max_retries: int = 2) -> None:
        if max_retries < 0:
            raise ValueError(f"max_retries must be at least 0, not {max_retries}")
        if address is None:
            for key, value in LOCAL_ENV.items():
                os.environ.setdefault(key, value)
        try:
            import ray
        except ImportError:
            raise BackendError(f"--backend ray needs Ray, which is not installed: {INSTALL_HINT}") from None
        self._ray = ray
        self._owns = False
        if not ray.is_initialized():
            self._init(address, num_cpus)
            self._owns = True
        self._task = ray.remote(num_cpus=1, max_retries=max_retries)(_call)
        self._in_flight = 0
        self._slots = self.slots()

    def _init(self, address: str | None, num_cpus: int) -> None:
        quiet: dict[str, Any] = {"log_to_driver": False, "logging_level": logging.WARNING}
        try:
            if address is None:
                self._ray.init(
                    address="local",
                    num_cpus=num_cpus,
                    include_dashboard=False,
                    object_store_memory=LOCAL_OBJECT_STORE_BYTES,
                    **quiet,
                )
            else:
                probe(address)
                self._ray.init(address=address, **quiet)
        except (ConnectionError, ValueError, RuntimeError) as e:
            where = "a local Ray instance" if address is None else f"the Ray cluster at `{address}`"
            raise BackendError(f"cannot start {where}: {e}") from None

    def slots(self) -> int:
        """CPUs of the cluster now (an autoscaling cluster may grow or shrink while a run goes on)."""
        return max(1, int(self._ray.cluster_resources().get("CPU", 1)))

    @property
    def running(self) -> int:
        """Tasks submitted and not finished, at most one per CPU of the cluster (as last looked up)."""
        return min(self._in_flight, self._slots)

    def map_unordered(
        self, fn: Callable[[J], R], jobs: Sequence[J], lost: Callable[[J, str], R]
    ) -> Iterator[R]:
        """Run ``fn`` on every job as a task; yield each result as it finishes.

        At most two tasks per CPU are submitted at once, so a stopped run leaves little behind and a
        cluster that grows gets more. Closing the iterator early cancels the tasks in flight
        (``ray.cancel(force=True)`` ends their workers).
        """
        ray = self._ray
        queue = list(reversed(jobs))
        pending: dict[Any, J] = {}
        try:
            while queue or pending:
                self._slots = self.slots()
                while queue and len(pending) < 2 * self._slots:
                    job = queue.pop()
                    pending[self._task.remote(fn, job)] = job
                self._in_flight = len(pending)
                ready, _ = ray.wait(list(pending), num_returns=1)
                for ref in ready:
                    job = pending.pop(ref)
                    try:
                        result: R = ray.get(ref)
                    except ray.exceptions.RayError as e:
                        result = lost(job, _why(e))
                    self._in_flight = len(pending)
                    yield result
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)
            self._in_flight = 0

    def close(self) -> None:
        """Stop the local instance this backend started (or disconnect from the cluster)."""
        if self._owns:
            self._ray.shutdown()
            self._owns = False


def probe(address: str, timeout_s: float = CONNECT_TIMEOUT_S) -> None:
    """Check that something listens at ``address`` (``HOST:PORT`` or ``ray://HOST:PORT``).

    ``auto`` and addresses without a port are left to Ray, which fails at once when it finds no
    cluster for them.

    Raises:
        BackendError: the port does not accept a connection within ``timeout_s``.
    """
    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not port.isdigit():
        return
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s).close()
    except OSError as e:
        raise BackendError(f"cannot reach the Ray cluster at `{address}`: {e}") from None


def _why(error: BaseException) -> str:
    """A one-line reason from a Ray error (its message runs to a paragraph)."""
    first = str(error).strip().splitlines()[0] if str(error).strip() else ""
    return f"{type(error).__name__}: {first}"[:300]
