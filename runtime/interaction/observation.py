"""Build the observation LiLo-VLA gives a skill policy from a world: the masked wrist image, the
end-effector pose in the reference object's frame, the gripper opening and the instruction.

A remote (VLA) policy gets the rendered, masked wrist image. The embedded scripted policy gets no image
(:data:`NO_IMAGE`) and reads what the image would show from privileged state instead: the true
end-effector pose (``T_world_ee``) and the reference object's live tilt (``reference_tip_rad``), besides
the extras the backend adds (:mod:`runtime.interaction.scripted` lists them)."""

from __future__ import annotations

from collections.abc import Collection, Mapping
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from runtime.geometry import FloatArray, inverse

from .masking import ImageArray, SegArray, mask_non_targets
from .policy import Observation

NO_IMAGE: ImageArray = np.zeros((0, 0, 3), dtype=np.uint8)
"""The wrist image of an observation built without rendering (for policies that need no pixels)."""
EXTRA_REFERENCE_TIP = "reference_tip_rad"
"""Observation extra: how far the reference object has tipped since the skill began (the angle between
its z axis now and then), radians; what the wrist camera shows a learned policy of an object pushed
over, for a policy that reads no pixels."""
EXTRA_REFERENCE_NOW = "reference_pose_now"
"""Observation extra: (4, 4) the reference object's live pose in its frame of when the skill began
(``inverse(T_world_ref) @ T_world_ref_now``): where the wrist camera would show an object the hand has
moved, for a policy that reads no pixels and plans again after moving it."""


class CameraFrame(Protocol):
    """One rendered camera image with its segmentation."""

    @property
    def rgb(self) -> ImageArray:
        """(H, W, 3) uint8 colour image."""
        ...

    @property
    def seg(self) -> SegArray:
        """(H, W) int32 segmentation image."""
        ...

    @property
    def seg_names(self) -> Mapping[int, str | None]:
        """Segmentation id → object name (None for the table, the robot, the background)."""
        ...

    @property
    def robot_mask(self) -> npt.NDArray[np.bool_]:
        """(H, W) bool, the robot's pixels (the gripper), never masked."""
        ...


class InteractionWorld(Protocol):
    """What the interaction module needs of a world: poses, the gripper, the wrist camera, actions."""

    def object_pose(self, name: str) -> FloatArray:
        """``T_world_obj`` (4, 4) of a scene object (origin at its bottom centre, z up)."""
        ...

    def ee_pose(self) -> FloatArray:
        """``T_world_ee`` (4, 4) of the end effector."""
        ...

    def gripper_width_m(self) -> float:
        """The gripper's opening in metres."""
        ...

    def render(self, camera: str) -> CameraFrame:
        """Render a camera (``wrist`` or ``agentview``)."""
        ...

    def apply_action(self, action: FloatArray) -> None:
        """One control step of a 7-D delta end-effector action (world-frame dpos_m, axis-angle, gripper)."""
        ...


def build_observation(
    world: InteractionWorld,
    *,
    T_world_ref: FloatArray,
    keep: Collection[str],
    instruction: str,
    skill: str,
    category: str,
    extras: Mapping[str, Any] | None = None,
    render: bool = True,
    masking: bool = True,
    camera: str = "wrist",
    reference: str | None = None,
    cameras: Collection[str] = (),
) -> Observation:
    """The observation of one control step.

    Args:
        world: the world to observe.
        T_world_ref: (4, 4) pose of the reference object, as perceived when the skill began.
        keep: the objects left unmasked (the reference object and the held object).
        instruction: the skill's instruction.
        skill: the skill's name.
        category: the reference object's category.
        extras: further named inputs for the policy.
        render: render the wrist camera; without it the image is :data:`NO_IMAGE`.
        masking: cover every object outside ``keep`` with a black rectangle.
        camera: the camera to render.
        reference: the reference object's name: the observation's extras then say how far it has
            tipped since ``T_world_ref`` (:data:`EXTRA_REFERENCE_TIP`) and where it is now
            (:data:`EXTRA_REFERENCE_NOW`).
        cameras: further cameras to render (``agentview``, the third-person view), each into the
            extra ``<camera>_rgb``, unmasked: what a stock checkpoint was trained on.

    Returns:
        The observation, with ``T_obj_ee = inverse(T_world_ref) @ T_world_ee``.
    """
    T_world_ee = world.ee_pose()
    image = NO_IMAGE
    if render:
        frame = world.render(camera)
        image = frame.rgb
        if masking:
            image = mask_non_targets(frame.rgb, frame.seg, frame.seg_names, keep, foreground=frame.robot_mask)
    named = dict(extras or {})
    if reference is not None:
        T_world_now = world.object_pose(reference)
        up_now = T_world_now[:3, 2]
        named[EXTRA_REFERENCE_TIP] = float(np.arccos(np.clip(up_now @ T_world_ref[:3, 2], -1.0, 1.0)))
        named[EXTRA_REFERENCE_NOW] = inverse(T_world_ref) @ T_world_now
    for name in cameras:
        named[f"{name}_rgb"] = world.render(name).rgb
    return Observation(
        wrist_rgb=image,
        T_obj_ee=inverse(T_world_ref) @ T_world_ee,
        gripper=float(world.gripper_width_m()),
        instruction=instruction,
        skill=skill,
        category=category,
        extras=named,
        T_world_ee=T_world_ee,
    )
