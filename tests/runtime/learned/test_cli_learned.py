"""``lilo collect``'s flags: the help states the defaults that apply; Σ = 0 is accepted."""

from __future__ import annotations

import argparse
import math

import numpy as np
import pytest

from runtime import cli_learned
from runtime.interaction.trials import GaussianPerturbation
from runtime.learned.collect import CollectConfig


def test_the_help_states_the_perturbation_that_applies() -> None:
    default = GaussianPerturbation()
    assert cli_learned.SIGMA_POS_M == default.sigma_pos_m == CollectConfig().sigma_pos_m
    assert math.isclose(math.radians(cli_learned.SIGMA_ROT_DEG), default.sigma_rot_rad)
    assert CollectConfig().sigma_rot_rad == default.sigma_rot_rad


def test_a_zero_sigma_is_accepted_and_starts_at_the_approach_pose_itself(
    capsys: pytest.CaptureFixture[str],
) -> None:
    parser = argparse.ArgumentParser(prog="lilo")
    cli_learned.add_collect_parser(parser.add_subparsers())
    args = parser.parse_args(["collect", "d", "--sigma-pos-m", "0", "--sigma-rot-deg", "0"])
    assert args.sigma_pos_m == 0.0 and args.sigma_rot_deg == 0.0  # the ablation's Σ = 0
    xi = GaussianPerturbation(0.0, 0.0).sample(np.random.default_rng(7))
    assert np.array_equal(xi, np.zeros(6))
    with pytest.raises(SystemExit):
        parser.parse_args(["collect", "d", "--sigma-pos-m", "-0.01"])
    assert "a standard deviation must be 0 or more, not -0.01" in capsys.readouterr().err
