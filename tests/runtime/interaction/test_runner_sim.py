"""The skill runner and the trial harness in the pybullet world: real skills, masking, budgets."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from lilo_dsl.worlds import shipped_scene
from runtime.interaction.observation import build_observation
from runtime.interaction.policy import Observation
from runtime.interaction.runner import PolicyError, StopReason, run_skill
from runtime.interaction.scripted import ScriptedPolicy
from runtime.interaction.trials import (
    Perturbation,
    SkillCase,
    approach_of,
    load_cases,
    run_trial,
    teleport_to,
)
from runtime.sim import SimWorld

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def cases() -> dict[str, SkillCase]:
    return {c.id: c for c in load_cases()}


@pytest.fixture(scope="module")
def world() -> SimWorld:
    w = SimWorld.from_manifest(shipped_scene("soup_cheese"))
    yield w
    w.close()


class Fixed:
    """A scripted test double: answers the same chunk every time, and records what it saw."""

    def __init__(self, chunk: np.ndarray) -> None:
        self.chunk = chunk
        self.seen: list[Observation] = []

    def reset(self, instruction: str) -> None:
        self.seen.clear()

    def act(self, observation: Observation) -> np.ndarray:
        self.seen.append(observation)
        return self.chunk


def test_catalogue_has_the_22_skills(cases: dict[str, SkillCase]) -> None:
    assert list(cases) == [f"S{i}" for i in range(1, 23)]
    assert cases["S2"].setup[0].skill == "pick" and cases["S2"].step.skill == "place"
    assert cases["S14"].step.skill == "turn_on" and not cases["S14"].setup


def test_pick_and_place_succeed_from_canonical_and_perturbed_starts(
    world: SimWorld, cases: dict[str, SkillCase]
) -> None:
    # At least two of three layouts each (the clean skills succeed; no one layout's luck decides).
    picks = [run_trial(world, cases["S3"], ScriptedPolicy(), seed=s) for s in (1, 2, 3)]
    assert sum(t.success for t in picks) >= 2, [t.failed for t in picks]
    assert all(t.result is not None and t.result.stopped is StopReason.DONE for t in picks if t.success)
    placed = 0
    for s in (1, 2, 3):
        place = run_trial(world, cases["S2"], ScriptedPolicy(), seed=s, perturbation=Perturbation())
        if place.success:
            placed += 1
            assert world.evaluate("in", ["alphabet_soup_1", "basket_1"])
    assert placed >= 2


def test_masked_wrist_image_hides_other_objects(world: SimWorld, cases: dict[str, SkillCase]) -> None:
    world.reset(3)
    step = cases["S1"].step
    assert teleport_to(world, approach_of(world, step) @ _up(0.15))  # high enough to see the neighbours
    frame = world.render("wrist")
    obs = build_observation(
        world,
        T_world_ref=world.object_pose("alphabet_soup_1"),
        keep={"alphabet_soup_1"},
        instruction=step.instruction,
        skill="pick",
        category="alphabet_soup",
    )
    names = {v: k for k, v in frame.seg_names.items() if v is not None}
    target = frame.seg == names["alphabet_soup_1"]
    others = (frame.seg > 0) & ~target
    assert target.any() and others.any(), "the test view should show the target and another object"
    assert np.array_equal(obs.wrist_rgb[target], frame.rgb[target])
    assert np.all(obs.wrist_rgb[others & ~frame.robot_mask] == 0)
    assert np.array_equal(obs.wrist_rgb[frame.robot_mask], frame.rgb[frame.robot_mask])
    assert np.allclose(obs.T_obj_ee, np.linalg.inv(world.object_pose("alphabet_soup_1")) @ world.ee_pose())


def test_the_observation_says_how_far_the_reference_has_tipped(world: SimWorld) -> None:
    from runtime.interaction.observation import EXTRA_REFERENCE_TIP

    world.reset(4)
    T_then = world.object_pose("alphabet_soup_1")
    kw: dict[str, Any] = dict(keep=set(), instruction="x", skill="pick", category="soup", render=False)
    assert EXTRA_REFERENCE_TIP not in build_observation(world, T_world_ref=T_then, **kw).extras
    obs = build_observation(world, T_world_ref=T_then, reference="alphabet_soup_1", **kw)
    assert obs.extras[EXTRA_REFERENCE_TIP] == pytest.approx(0.0, abs=1e-6)
    tipped = T_then.copy()
    c, s_ = np.cos(0.3), np.sin(0.3)
    tipped[:3, :3] = T_then[:3, :3] @ np.array([[1.0, 0.0, 0.0], [0.0, c, -s_], [0.0, s_, c]])
    world.set_object_pose("alphabet_soup_1", tipped)
    obs = build_observation(world, T_world_ref=T_then, reference="alphabet_soup_1", **kw)
    assert obs.extras[EXTRA_REFERENCE_TIP] == pytest.approx(0.3, abs=1e-4)


def _up(dz: float) -> np.ndarray:
    T = np.eye(4)
    T[2, 3] = -dz  # the end effector's z points down
    return T


def test_runner_stops_at_the_budget_and_on_an_empty_chunk(world: SimWorld) -> None:
    world.reset(0)
    hold = Fixed(np.tile([0, 0, 0, 0, 0, 0, -1.0], (8, 1)))
    kw = {"skill": "pick", "reference": "cream_cheese_1", "category": "cream_cheese", "instruction": "x"}
    result = run_skill(world, hold, max_steps=13, render=True, target_objects=[], **kw)
    assert (result.stopped, result.steps, result.chunks) == (StopReason.BUDGET, 13, 2)
    assert hold.seen[0].wrist_rgb.shape == (128, 128, 3)
    done = run_skill(world, Fixed(np.zeros((0, 7))), max_steps=13, render=False, target_objects=[], **kw)
    assert (done.stopped, done.steps) == (StopReason.DONE, 0)
    with pytest.raises(PolicyError, match=r"\(8, 6\)"):
        run_skill(world, Fixed(np.zeros((8, 6))), max_steps=13, render=False, target_objects=[], **kw)


def _knock_over(world: SimWorld, name: str, yaw_rad: float) -> None:
    """Lay ``name`` on its side where it stands (as a failed grasp leaves it), resting on the table."""
    from runtime.geometry import rot_z

    T = world.object_pose(name)
    floor = world.object_aabb(name)[0][2]
    c, s = 0.0, 1.0  # a quarter turn about the object's x
    T_lying = np.eye(4)
    T_lying[:3, :3] = rot_z(yaw_rad) @ np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    T_lying[:3, 3] = T[:3, 3]
    world.set_object_pose(name, T_lying)
    T_lying[2, 3] += floor - world.object_aabb(name)[0][2] + 0.002
    world.set_object_pose(name, T_lying)
    world.settle(1.0)


@pytest.mark.parametrize(("case", "yaw_rad"), [("S1", 0.4), ("S3", -1.1)])
def test_a_knocked_over_can_or_box_is_picked_lying_then_placed(
    world: SimWorld, cases: dict[str, SkillCase], case: str, yaw_rad: float
) -> None:
    """After a failed pick knocks the object over, the retry grasps it lying on its side, from above
    and across its body; the place then lets it go at the height it hangs below the gripper."""
    from runtime.interaction.trials import carry_to, check, execute, skill_extras

    pick = cases[case].step
    world.reset(3)
    _knock_over(world, pick.objects[0], yaw_rad)
    tilt = np.degrees(np.arccos(world.object_pose(pick.objects[0])[2, 2]))
    assert 80.0 < tilt < 100.0
    assert teleport_to(world, approach_of(world, pick))
    execute(world, pick, ScriptedPolicy())
    assert check(world, pick) is None
    extras = skill_extras(world, cases[{"S1": "S2", "S3": "S4"}[case]].step, pick.objects[0])
    bottom = np.asarray(extras["held_bottom_ee_m"])  # the lowest point in the end-effector frame
    assert bottom.shape == (3,) and 0.01 < bottom[2] < 0.06 and np.hypot(bottom[0], bottom[1]) < 0.08
    place = cases[{"S1": "S2", "S3": "S4"}[case]].step
    carry_to(world, approach_of(world, place))
    execute(world, place, ScriptedPolicy())
    assert check(world, place) is None, "the lying object is let go into the basket"


def test_a_setup_that_keeps_failing_fails_the_trial_and_says_so(
    world: SimWorld, cases: dict[str, SkillCase]
) -> None:
    from runtime.interaction.scripted import Noise

    hopeless = ScriptedPolicy(Noise.at_level(40.0), rng=np.random.default_rng(0))
    outcome = run_trial(world, cases["S2"], ScriptedPolicy(), seed=4, setup_policy=hopeless, setup_tries=2)
    assert not outcome.success and outcome.failed is not None
    assert outcome.failed.startswith("setup: `pick(alphabet_soup)` failed")
    clean = [
        run_trial(world, cases["S2"], ScriptedPolicy(), seed=s, setup_policy=ScriptedPolicy(), setup_tries=2)
        for s in (4, 5, 6)
    ]
    assert sum(t.success for t in clean) >= 2, [t.failed for t in clean]
