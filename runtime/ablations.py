"""The paper's ablations, and which skill policies each can change: an ablation that cannot change a
policy is refused before anything runs, so no table reports it as if it had been measured."""

from __future__ import annotations

ABLATIONS = ("no-recovery", "no-repair", "no-reaching", "no-masking")
"""``no-recovery``: every step is exhausted by its first failure, and no goal repair; ``no-repair``: a
path that succeeded with its goal false ends there (no goal repair, docs/interpreter.md); ``no-reaching``:
the policy starts where the previous skill ended; ``no-masking``: the wrist image keeps the non-target
objects."""


def repairs(ablation: str | None) -> bool:
    """Whether a run under ``ablation`` repairs its goal: all but ``no-recovery`` and ``no-repair``."""
    return ablation not in ("no-recovery", "no-repair")


def reads_pixels(policy: str) -> bool:
    """Whether the policy named by ``--policy`` sees the wrist image: a policy server and the learned
    policy (``learned[:PATH]``) do, the embedded scripted policy (``embedded``, ``embedded:LEVEL``)
    renders none."""
    return not (policy == "embedded" or policy.startswith("embedded:"))


def refusal(policy: str, ablation: str | None) -> str | None:
    """Why ``ablation`` cannot be run with ``policy`` (one line), or None when it can."""
    if ablation == "no-masking" and not reads_pixels(policy):
        return (
            f"--ablation no-masking cannot change policy `{policy}`: it reads no pixels (the scripted "
            "expert gets no wrist image), so there is nothing to mask; use the learned policy "
            "(learned[:PATH]) or a policy server (openpi://HOST:PORT or http://HOST:PORT)"
        )
    return None
