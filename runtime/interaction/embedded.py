"""Named embedded policies: ``embedded`` (the clean scripted controllers) and noisy levels of it.

A name is ``embedded``, ``embedded:<level name>`` (see :data:`LEVELS`) or ``embedded:<float>`` (a raw
noise level, see :meth:`~runtime.interaction.scripted.Noise.at_level`).
"""

from __future__ import annotations

import numpy as np

from lilo_dsl.errors import LiloError

from .scripted import Noise, ScriptedPolicy

LEVELS: dict[str, float] = {"clean": 0.0, "noisy-80": 2.0}
"""Named noise levels. ``noisy-80`` is calibrated with ``benchmarks/bench_skills.py --levels`` to about
80 % average atomic success over the 22 skills from canonical starts (the paper's figure for its VLA):
levels 0.4 / 0.7 / 1 / 2 / 3 / 4 gave 100 / 97 / 95.5 / 81 / 68 / 48.5 % (6 trials per skill each)."""


class PolicyNameError(LiloError):
    """A policy name that names no embedded policy."""


def noise_level(name: str) -> float:
    """The noise level of an embedded policy name; a bad name raises :class:`PolicyNameError`."""
    head, _, level = name.partition(":")
    if head != "embedded":
        raise PolicyNameError(f"`{name}` is not an embedded policy (expected `embedded` or `embedded:LEVEL`)")
    if not level:
        return 0.0
    if level in LEVELS:
        return LEVELS[level]
    try:
        value = float(level)
    except ValueError:
        known = ", ".join(LEVELS)
        raise PolicyNameError(
            f"`{name}`: unknown level `{level}` (known: {known}, or a number >= 0)"
        ) from None
    if not np.isfinite(value) or value < 0.0:
        raise PolicyNameError(f"`{name}`: the noise level must be a finite number >= 0")
    return value


def embedded_policy(name: str = "embedded", seed: int = 0) -> ScriptedPolicy:
    """The embedded scripted policy of a name, its noise drawn from ``seed``."""
    return ScriptedPolicy(Noise.at_level(noise_level(name)), rng=np.random.default_rng(seed))
