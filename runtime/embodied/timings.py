"""Where an embodied episode's wall time went: reach planning, arm motion, skills, policy inference."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class Timings:
    """Where an episode's wall time went, in seconds."""

    reach_plan_s: float = 0.0
    reach_move_s: float = 0.0
    skill_s: float = 0.0
    policy_s: float = 0.0
    reaches: int = 0
    skills: int = 0

    def reset(self) -> None:
        """Start counting from zero (a new episode in a reused world)."""
        self.__init__()  # type: ignore[misc]

    def as_dict(self) -> dict[str, float]:
        """Rounded figures for traces and summaries."""
        return {k: round(float(v), 3) for k, v in self.__dict__.items()}
