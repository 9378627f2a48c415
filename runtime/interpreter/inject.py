"""Failure injection: which step executions are made to fail, by schedule (``--fail STEP[:EXEC]``) or
at random (``--fail-rate P --seed N``), deterministically."""

from __future__ import annotations

import random
import re
from collections.abc import Iterable, Mapping

from lilo_dsl.errors import LiloError

_SPEC = re.compile(r"\s*(\d+)\s*(?::\s*(\d+)\s*)?")


class InjectionError(LiloError):
    """A failure injection is malformed or names a step the program does not have."""


def parse_fail(spec: str) -> tuple[int, int]:
    """``"6"`` → ``(6, 1)``, ``"6:2"`` → ``(6, 2)``: step and execution, both from 1.

    Raises:
        InjectionError: the text is not ``STEP`` or ``STEP:EXEC`` with positive integers.
    """
    m = _SPEC.fullmatch(spec)
    if m is None or int(m.group(1)) < 1 or (m.group(2) is not None and int(m.group(2)) < 1):
        raise InjectionError(
            f"`--fail {spec}`: expected STEP or STEP:EXEC with positive integers, such as 6 or 6:2"
        )
    return int(m.group(1)), int(m.group(2) or 1)


FailSpec = int | tuple[int, int] | str


class FailureSchedule:
    """Decides, per step execution, whether an injected failure makes it fail.

    Attributes:
        scheduled: the ``(step, execution)`` pairs that fail.
        rate: the probability that any other execution fails.
        seed: the seed of the random draws.
    """

    def __init__(
        self,
        fail: Iterable[FailSpec] | Mapping[int, int | Iterable[int]] = (),
        rate: float = 0.0,
        seed: int = 0,
    ) -> None:
        """Build a schedule.

        Args:
            fail: ``6``, ``(6, 2)`` or ``"6:2"`` items, or a mapping ``{6: [1, 2], 14: 1}`` of step to
                the execution(s) that fail.
            rate: probability in [0, 1] that an execution fails; drawn once per execution, in run order.
            seed: seed of the random draws.

        Raises:
            InjectionError: a malformed item or a rate outside [0, 1].
        """
        pairs: set[tuple[int, int]] = set()
        if isinstance(fail, Mapping):
            for step, execs in fail.items():
                for e in [execs] if isinstance(execs, int) else execs:
                    pairs.add(parse_fail(f"{step}:{e}"))
        else:
            for item in fail:
                if isinstance(item, str):
                    pairs.add(parse_fail(item))
                elif isinstance(item, tuple):
                    pairs.add(parse_fail(f"{item[0]}:{item[1]}"))
                else:
                    pairs.add(parse_fail(str(item)))
        if not 0.0 <= rate <= 1.0:
            raise InjectionError(f"`--fail-rate {rate}`: the rate must lie between 0 and 1")
        self.scheduled = frozenset(pairs)
        self.rate = rate
        self.seed = seed
        self._rng = random.Random(seed)

    def validate(self, steps: int) -> None:
        """Check every scheduled step exists in a program of ``steps`` steps.

        Raises:
            InjectionError: naming the first step out of range.
        """
        for step, execution in sorted(self.scheduled):
            if step > steps:
                raise InjectionError(
                    f"`--fail {step}:{execution}`: the program has {steps} step{'s' if steps != 1 else ''}"
                )

    def reset(self) -> None:
        """Restart the random draws from the seed (done at the start of every run)."""
        self._rng = random.Random(self.seed)

    def fails(self, step: int, execution: int) -> bool:
        """Whether execution ``execution`` of step ``step`` fails. Draws once per call when a rate is set."""
        drawn = self.rate > 0.0 and self._rng.random() < self.rate
        return (step, execution) in self.scheduled or drawn
