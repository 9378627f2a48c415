"""Record a skill execution frame by frame: what a learned policy would see, and what the expert did.

A :class:`FrameRecorder` is the :class:`~runtime.interaction.trials.SkillRecorder` of a trial. Before
each action is applied it renders the wrist camera once and builds the deployment observation from it
(:func:`~runtime.interaction.observation.build_observation` with masking, so the masked image is the
one a policy gets at deployment), keeping the unmasked image and the foreground mask of that render.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from runtime.geometry import FloatArray
from runtime.interaction.masking import pixels_of
from runtime.interaction.observation import build_observation

from .features import WRIST_HW, Frame, pose9, state_vector

if TYPE_CHECKING:
    from lilo_dsl.plan import PlanStep
    from runtime.sim import SimWorld
    from runtime.sim.camera import RenderedView


class _Remembering:
    """A world seen through :func:`build_observation` that keeps the last wrist view it rendered."""

    def __init__(self, world: SimWorld) -> None:
        self.world = world
        self.last: RenderedView | None = None

    def object_pose(self, name: str) -> FloatArray:
        return self.world.object_pose(name)

    def ee_pose(self) -> FloatArray:
        return self.world.ee_pose()

    def gripper_width_m(self) -> float:
        return self.world.gripper_width_m()

    def render(self, camera: str) -> RenderedView:
        self.last = self.world.render(camera)
        return self.last

    def apply_action(self, action: FloatArray) -> None:
        self.world.apply_action(action)


class FrameRecorder:
    """Collects the :class:`~runtime.learned.features.Frame` of every control step of one skill.

    ``begin`` starts a new recording (the reference object's pose is taken then, as the runner
    perceives it once when the skill begins); ``frames`` holds the steps recorded since.
    """

    def __init__(self) -> None:
        self.frames: list[Frame] = []
        self._world: _Remembering | None = None
        self._step: PlanStep | None = None
        self._T_world_ref: FloatArray = np.eye(4)
        self._keep: set[str] = set()
        self.category = ""

    def begin(self, world: SimWorld, step: PlanStep) -> None:
        """Start recording ``step`` in ``world`` from the robot's present pose."""
        if step.reference is None:
            raise ValueError(f"step `{step.text}` has no reference object")
        self._world = _Remembering(world)
        self._step = step
        self._T_world_ref = world.object_pose(step.reference)
        self._keep = {step.reference, *([step.hand_before] if step.hand_before else [])}
        self.category = world.category(step.reference)
        self.frames = []

    def record(self, action: FloatArray) -> None:
        """Render and record the frame of the step whose action is ``action`` (7,)."""
        if self._world is None or self._step is None:
            raise RuntimeError("record() before begin()")
        obs = build_observation(
            self._world,
            T_world_ref=self._T_world_ref,
            keep=self._keep,
            instruction=self._step.instruction,
            skill=self._step.skill,
            category=self.category,
            render=True,
            masking=True,
        )
        view = self._world.last
        if view is None or view.rgb.shape[:2] != WRIST_HW:
            got = None if view is None else view.rgb.shape[:2]
            raise ValueError(f"the wrist camera renders {got}, the dataset stores {WRIST_HW}")
        foreground = pixels_of(view.seg, view.seg_names, self._keep) | view.robot_mask
        T_world_ee = obs.T_world_ee if obs.T_world_ee is not None else self._world.ee_pose()
        self.frames.append(
            Frame(
                wrist=obs.wrist_rgb,
                wrist_unmasked=view.rgb,
                foreground=np.asarray(foreground, dtype=bool),
                state=state_vector(obs.T_obj_ee, obs.gripper),
                ee_pose_world=pose9(T_world_ee),
                action=np.asarray(action, dtype=np.float32).copy(),
            )
        )
