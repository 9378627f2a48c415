"""Named embedded policies: ``embedded`` (the clean scripted controllers) and noisy versions of it.

Every one is the scripted expert of :mod:`runtime.interaction.scripted`: it reads privileged simulator
state (true poses, the held object's category and bounding box, the true poses of what a container
holds, tables written from the object models; the list is in that module) and no pixels.

A name is ``embedded``, ``embedded:clean``, ``embedded:<profile>`` (a calibrated noise profile shipped in
``noise_profiles/<profile>.yaml``, such as ``noisy-80``) or ``embedded:<float>`` (one raw noise level for
every skill, see :meth:`~runtime.interaction.scripted.Noise.at_level`).

A profile gives each skill instruction its own noise level, so that every skill, not only their
average, has the calibrated success: the same metric noise is harmless to a wide butter box and ruinous
to a narrow can. ``benchmarks/bench_skills.py --fit`` writes a profile from a sweep of levels.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from lilo_dsl.errors import LiloError

from .scripted import Noise, NoiseProfile, ScriptedPolicy

PROFILE_DIR = Path(__file__).with_name("noise_profiles")
CLEAN = "clean"


class PolicyNameError(LiloError):
    """A policy name that names no embedded policy, or a profile file that cannot be read."""


class SkillLevel(BaseModel):
    """One skill of a profile: its instruction, its calibrated level and what the sweep measured."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    instruction: str = Field(min_length=1)
    level: float = Field(ge=0.0, allow_inf_nan=False)
    measured: dict[float, float] = Field(
        default_factory=dict, description="Success rate at each swept level (canonical starts)."
    )
    trials: dict[float, int] = Field(default_factory=dict, description="Trials behind each measured rate.")


class ProfileFile(BaseModel):
    """A noise profile as written by ``bench_skills.py --fit`` (``noise_profiles/<name>.yaml``)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    target: float = Field(gt=0.0, le=1.0, description="The atomic success each level was fitted to.")
    default: float = Field(ge=0.0, allow_inf_nan=False, description="The level of an unlisted instruction.")
    trials: int = Field(ge=1, description="The fewest trials behind any measured rate.")
    command: str = Field(description="The commands that produced the profile.")
    skills: dict[str, SkillLevel]

    def profile(self) -> NoiseProfile:
        """The policy-side profile: instruction → level."""
        return NoiseProfile(self.default, tuple((s.instruction, s.level) for s in self.skills.values()))


def profile_names() -> list[str]:
    """The named levels: ``clean`` and every shipped profile."""
    return [CLEAN, *sorted(p.stem for p in PROFILE_DIR.glob("*.yaml"))]


def read_profile(path: Path) -> ProfileFile:
    """Read and validate a profile file; any problem raises :class:`PolicyNameError` naming the file."""
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as e:
        raise PolicyNameError(f"{path}: cannot read the noise profile: {e}") from e
    except yaml.YAMLError as e:
        raise PolicyNameError(f"{path}: not valid YAML: {e}") from e
    try:
        return ProfileFile.model_validate(data)
    except ValidationError as e:
        first = e.errors()[0]
        where = ".".join(str(p) for p in first["loc"]) or "the top level"
        raise PolicyNameError(f"{path}: {where}: {first['msg']}") from e


@cache
def _shipped(name: str) -> NoiseProfile:
    return read_profile(PROFILE_DIR / f"{name}.yaml").profile()


def noise_profile(name: str) -> NoiseProfile:
    """The noise profile of an embedded policy name; a bad name raises :class:`PolicyNameError`."""
    head, _, level = name.partition(":")
    if head != "embedded":
        raise PolicyNameError(f"`{name}` is not an embedded policy (expected `embedded` or `embedded:LEVEL`)")
    if not level or level == CLEAN:
        return NoiseProfile()
    if "/" not in level and (PROFILE_DIR / f"{level}.yaml").is_file():
        return _shipped(level)
    try:
        value = float(level)
    except ValueError:
        known = ", ".join(profile_names())
        raise PolicyNameError(
            f"`{name}`: unknown level `{level}` (known: {known}, or a number >= 0)"
        ) from None
    if not np.isfinite(value) or value < 0.0:
        raise PolicyNameError(f"`{name}`: the noise level must be a finite number >= 0")
    return NoiseProfile(value)


def embedded_policy(name: str = "embedded", seed: int = 0) -> ScriptedPolicy:
    """The embedded scripted policy of a name, its noise drawn from ``seed``."""
    profile = noise_profile(name)
    noise: Noise | NoiseProfile = profile if profile.levels else Noise.at_level(profile.default)
    return ScriptedPolicy(noise, rng=np.random.default_rng(seed))


def fit_level(measured: dict[float, float], target: float, trials: dict[float, int] | None = None) -> float:
    """The noise level at which a skill's success falls to ``target``, from a sweep of levels.

    The measured rates (weighted by their ``trials``, equal weights without) are made non-increasing in
    the level, pooled where a noisier level did better, which only sampling does; then the crossing of
    ``target`` is interpolated linearly between the two levels around it. A skill already below the
    target at the lowest level gets that level; one that never falls to it gets the highest.
    """
    levels = sorted(measured)
    if not levels:
        raise ValueError("no measured levels to fit")
    # Pool adjacent violators: blocks of (weighted sum, weight, levels) whose means do not increase.
    blocks: list[list[float]] = []
    for lv in levels:
        weight = float(trials.get(lv, 1) if trials else 1)
        blocks.append([measured[lv] * weight, weight, 1.0])
        while len(blocks) > 1 and blocks[-1][0] / blocks[-1][1] > blocks[-2][0] / blocks[-2][1]:
            total, count, n = blocks.pop()
            blocks[-1][0] += total
            blocks[-1][1] += count
            blocks[-1][2] += n
    rates = [total / count for total, count, n in blocks for _ in range(int(n))]
    if rates[0] <= target:
        return levels[0]
    for i in range(1, len(levels)):
        (l0, r0), (l1, r1) = (levels[i - 1], rates[i - 1]), (levels[i], rates[i])
        if r1 <= target < r0:
            return l0 + (r0 - target) / (r0 - r1) * (l1 - l0)
    return levels[-1]
