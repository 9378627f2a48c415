"""The protocol every dispatch backend implements, and its error."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Protocol, TypeVar

from lilo_dsl.errors import LiloError

J = TypeVar("J")
R = TypeVar("R")

LostFn = Callable[[J, str], R]
"""What stands in for a job's result when the job was lost (its worker or node died past every retry,
or its result could not be brought back): the job and a one-line reason."""


class BackendError(LiloError):
    """A backend cannot be used: its package is not installed, or its cluster cannot be reached."""


class Backend(Protocol):
    """Runs jobs in workers; results come back in the order the jobs finish, each exactly once.

    A job is a picklable value, the job function a module-level function (or a ``functools.partial``
    of one) that a worker can import; both must be seeded by the job alone, so a job's result does
    not depend on the worker, the order or the backend.
    """

    name: str

    @property
    def running(self) -> int:
        """Jobs handed to a worker and not finished yet, at most one per worker slot."""
        ...

    def map_unordered(
        self, fn: Callable[[J], R], jobs: Sequence[J], lost: Callable[[J, str], R]
    ) -> Iterator[R]:
        """Run ``fn`` on every job; yield each result (or ``lost(job, why)``) as it finishes.

        Closing the iterator early cancels the jobs still in flight.
        """
        ...

    def close(self) -> None:
        """Release the workers (and a cluster this backend started)."""
        ...
