"""``lilo collect``'s flags: the help states the defaults that apply."""

from __future__ import annotations

import math

from runtime import cli_learned
from runtime.interaction.trials import GaussianPerturbation
from runtime.learned.collect import CollectConfig


def test_the_help_states_the_perturbation_that_applies() -> None:
    default = GaussianPerturbation()
    assert cli_learned.SIGMA_POS_M == default.sigma_pos_m == CollectConfig().sigma_pos_m
    assert math.isclose(math.radians(cli_learned.SIGMA_ROT_DEG), default.sigma_rot_rad)
    assert CollectConfig().sigma_rot_rad == default.sigma_rot_rad
