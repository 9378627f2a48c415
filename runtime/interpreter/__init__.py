"""The execution core: runs a checked plan over a world, reacher and skill executor with the recovery
rules of LANGUAGE.md §5, and reports a :class:`Trace` of events and metrics."""

from runtime.interpreter.engine import Interpreter, holds, verify
from runtime.interpreter.inject import FailureSchedule, InjectionError, parse_fail
from runtime.interpreter.protocols import (
    Backend,
    FailureKind,
    Outcome,
    Reacher,
    SkillExecutor,
    World,
    WorldError,
)
from runtime.interpreter.trace import Event, Trace

__all__ = [
    "Backend",
    "Event",
    "FailureKind",
    "FailureSchedule",
    "InjectionError",
    "Interpreter",
    "Outcome",
    "Reacher",
    "SkillExecutor",
    "Trace",
    "World",
    "WorldError",
    "holds",
    "parse_fail",
    "verify",
]
