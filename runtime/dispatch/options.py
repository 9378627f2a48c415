"""The backend flags every dispatching command shares, and opening the backend they name."""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from runtime.dispatch.base import Backend, BackendError

BACKENDS = ("local", "ray")
DEFAULT_RETRIES = 2


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, not `{text}`") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected 0 or more, not {value}")
    return value


def add_backend_arguments(parser: Any) -> None:
    """Add ``--backend``, ``--workers``, ``--address`` and ``--retries`` to a subcommand's parser."""
    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        default="local",
        help="where jobs run: worker processes here (local, the default) or Ray tasks (ray)",
    )
    parser.add_argument(
        "--workers",
        type=_count,
        default=2,
        help="local: worker processes; ray without --address: CPUs of the Ray instance started here"
        " (default 2)",
    )
    parser.add_argument(
        "--address",
        default=None,
        help="ray: a running cluster to use (HOST:PORT of its head, ray://HOST:10001, or auto)"
        " instead of starting a Ray instance here",
    )
    parser.add_argument(
        "--retries",
        type=_count,
        default=DEFAULT_RETRIES,
        help=f"ray: reruns of a job whose worker or node died (default {DEFAULT_RETRIES})",
    )


@contextmanager
def open_backend(
    kind: str, *, workers: int = 2, address: str | None = None, retries: int = DEFAULT_RETRIES
) -> Iterator[Backend]:
    """The backend ``kind`` names, closed (its workers and any Ray instance it started) on exit.

    Raises:
        BackendError: a bad combination of flags, Ray not installed, or a cluster not reachable.
    """
    if workers < 1:
        raise BackendError("--workers must be at least 1")
    backend: Backend
    if kind == "local":
        if address is not None:
            raise BackendError("--address names a Ray cluster; it needs --backend ray")
        from runtime.dispatch.local import LocalPool

        backend = LocalPool(workers)
    elif kind == "ray":
        from runtime.dispatch.ray_cluster import RayBackend

        backend = RayBackend(address=address, num_cpus=workers, max_retries=retries)
    else:
        raise BackendError(f"unknown backend `{kind}`; expected one of {', '.join(BACKENDS)}")
    try:
        yield backend
    finally:
        backend.close()
