"""Embedded policy names: ``embedded``, ``embedded:<level name>``, ``embedded:<float>``."""

from __future__ import annotations

import pytest

from runtime.interaction.embedded import LEVELS, PolicyNameError, embedded_policy, noise_level
from runtime.interaction.scripted import Noise


def test_names_map_to_levels() -> None:
    assert noise_level("embedded") == 0.0
    assert noise_level("embedded:noisy-80") == LEVELS["noisy-80"] > 0.0
    assert noise_level("embedded:0.25") == 0.25
    assert embedded_policy("embedded:2", seed=1).noise == Noise.at_level(2.0)


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("openpi", "not an embedded policy"),
        ("embedded:loud", "unknown level `loud`"),
        ("embedded:-1", ">= 0"),
        ("embedded:nan", ">= 0"),
    ],
)
def test_bad_names_say_what_is_wrong(name: str, message: str) -> None:
    with pytest.raises(PolicyNameError, match=message):
        noise_level(name)
