"""The skill-policy factory: the policy a ``--policy`` name stands for (embedded, learned or a remote
server)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from runtime.errors import WorldUnavailable

if TYPE_CHECKING:
    from runtime.interaction.policy import SkillPolicy


def make_policy(spec: str, seed: int) -> tuple[SkillPolicy, bool]:
    """The skill policy named by ``--policy``, and whether it needs the wrist image rendered.

    ``embedded`` is the clean scripted policy; ``embedded:LEVEL`` adds the imperfection of a learned
    policy (``embedded:noisy-80``: each skill calibrated to about 80% success); ``learned`` is the
    shipped checkpoint of the learned wrist-image policy, ``learned:PATH`` another checkpoint of it
    (:mod:`runtime.learned.policy`; it reads the masked wrist image, so it needs rendering);
    ``openpi://HOST:PORT`` and ``http://HOST:PORT`` reach an openpi or OpenVLA-OFT server. The learned
    and embedded policies are deterministic given the observations; ``seed`` seeds the embedded noise.

    Raises:
        WorldUnavailable: an unknown embedded level, or a learned checkpoint that is missing or broken.
    """
    from runtime.interaction.embedded import PolicyNameError, embedded_policy

    if spec == "embedded" or spec.startswith("embedded:"):
        try:
            return embedded_policy(spec, seed), False
        except PolicyNameError as e:
            raise WorldUnavailable(str(e)) from e
    if spec == "learned" or spec.startswith("learned:"):
        from runtime.learned.policy import CheckpointError, LearnedPolicy

        try:
            return LearnedPolicy.load(spec), True
        except CheckpointError as e:
            raise WorldUnavailable(f"--policy {spec}: {e}") from e
    from runtime.interaction.remote.factory import remote_policy

    return remote_policy(spec), True


def close_policy(backend: Any) -> None:
    """Close the connection of a remote skill policy, if the backend's executor holds one."""
    close = getattr(getattr(backend.executor, "policy", None), "close", None)
    if callable(close):
        close()
