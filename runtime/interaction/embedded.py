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

An instruction the profile does not list (``pick up the ketchup`` in a generated program) gets the
level of its skill's ``defaults`` entry, the first whose instruction template it fits (the most
specific, see :class:`~runtime.interaction.scripted.NoiseProfile`): fitted by
``bench_skills.py --fit-defaults`` so that the skill's unlisted coverage cells succeed, pooled, as
often as the target. An instruction that fits no template gets ``default``. A profile file without
``defaults`` (written before they existed) gives every unlisted instruction ``default``, as it did.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from lilo_dsl.errors import LiloError

from .scripted import Noise, NoiseProfile, ScriptedPolicy, template_pattern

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


class SkillDefault(BaseModel):
    """The level of one skill's unlisted instructions: those that fit its template and no ``skills``
    entry lists. Fitted on ``cells`` (coverage cells whose instruction is unlisted, their success
    pooled: ``measured``), or, for a skill that was not swept, the median level of the listed skills
    ``from_skills`` (those whose instruction fits the template)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    template: str = Field(min_length=1, description="The skill's instruction template, as the library's.")
    level: float = Field(ge=0.0, allow_inf_nan=False)
    cells: list[str] = Field(default_factory=list, description="The coverage cells the level was fitted on.")
    measured: dict[float, float] = Field(
        default_factory=dict, description="The cells' pooled success at each swept level (canonical starts)."
    )
    trials: dict[float, int] = Field(default_factory=dict, description="Trials behind each measured rate.")
    from_skills: list[str] = Field(
        default_factory=list, description="Without cells: the listed skills whose median level this is."
    )

    @field_validator("template")
    @classmethod
    def _a_valid_template(cls, template: str) -> str:
        template_pattern(template)  # its ValueError names the template and the problem
        return template


class ProfileFile(BaseModel):
    """A noise profile as written by ``bench_skills.py --fit`` (``noise_profiles/<name>.yaml``)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    target: float = Field(gt=0.0, le=1.0, description="The atomic success each level was fitted to.")
    default: float = Field(
        ge=0.0,
        allow_inf_nan=False,
        description="The level of an instruction that no skill lists and that fits no template of defaults.",
    )
    trials: int = Field(ge=1, description="The fewest trials behind any measured rate.")
    command: str = Field(description="The commands that produced the profile.")
    skills: dict[str, SkillLevel]
    defaults: dict[str, SkillDefault] = Field(
        default_factory=dict,
        description="Per library skill: the level of its unlisted instructions (``--fit-defaults``).",
    )

    @model_validator(mode="after")
    def _defaults_are_distinct_and_known(self) -> ProfileFile:
        templates = [d.template for d in self.defaults.values()]
        twice = sorted({t for t in templates if templates.count(t) > 1})
        if twice:
            raise ValueError(f"defaults: the template `{twice[0]}` is given more than once")
        for skill, d in self.defaults.items():
            unknown = [sid for sid in d.from_skills if sid not in self.skills]
            if unknown:
                raise ValueError(f"defaults.{skill}.from_skills: {', '.join(unknown)} not among the skills")
        return self

    def profile(self) -> NoiseProfile:
        """The policy-side profile: instruction → level, template → level, and the default."""
        return NoiseProfile(
            self.default,
            tuple((s.instruction, s.level) for s in self.skills.values()),
            tuple((d.template, d.level) for d in self.defaults.values()),
        )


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
    per_instruction = profile.levels or profile.templates
    noise: Noise | NoiseProfile = profile if per_instruction else Noise.at_level(profile.default)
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
