"""The symbolic world: no physics, only the hand and the facts the skills establish."""

from runtime.symbolic.world import (
    ManualClock,
    SymbolicExecutor,
    SymbolicReacher,
    SymbolicWorld,
    symbolic_backend,
)

__all__ = ["ManualClock", "SymbolicExecutor", "SymbolicReacher", "SymbolicWorld", "symbolic_backend"]
