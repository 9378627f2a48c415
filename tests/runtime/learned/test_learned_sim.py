"""The learned policy in the pybullet world: it is given the rendered, masked wrist image of a real skill
trial (and the unmasked one under the no-masking ablation) and drives the arm through the runner."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest
from learned_demos import tiny_checkpoint

from lilo_dsl.worlds import shipped_scene
from runtime.interaction.policy import FloatArray, Observation
from runtime.interaction.runner import StopReason
from runtime.interaction.trials import load_cases, run_trial
from runtime.learned.policy import LearnedPolicy
from runtime.sim import SimWorld

pytestmark = pytest.mark.sim


class Watched(LearnedPolicy):
    """The learned policy, keeping the wrist images it was given."""

    def __init__(self) -> None:
        super().__init__(tiny_checkpoint(remaining_bias=7))
        self.images: list[np.ndarray] = []

    def act(self, observation: Observation) -> FloatArray:
        self.images.append(observation.wrist_rgb)
        if len(self.images) >= 3:  # three chunks are enough to see it drive the arm
            return np.zeros((0, 7))
        return super().act(observation)


@pytest.fixture(scope="module")
def world() -> Iterator[SimWorld]:
    w = SimWorld.from_manifest(shipped_scene("soup_cheese"))
    yield w
    w.close()


def test_it_drives_a_trial_from_the_rendered_masked_wrist_image(world: SimWorld) -> None:
    case = next(c for c in load_cases() if c.id == "S3")
    masked, unmasked = Watched(), Watched()
    start = world.ee_pose()
    outcome = run_trial(world, case, masked, seed=0, render=True)
    assert outcome.result is not None and outcome.result.stopped is StopReason.DONE
    assert outcome.result.steps == 16 and not np.allclose(world.ee_pose(), start)
    run_trial(world, case, unmasked, seed=0, render=True, masking=False)
    first, plain = masked.images[0], unmasked.images[0]
    assert first.shape == (128, 128, 3) and first.any()
    # Masking blacks out the other objects: the masked image has more black pixels than the plain one.
    assert (first.sum(axis=-1) == 0).sum() > (plain.sum(axis=-1) == 0).sum()
