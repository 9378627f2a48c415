"""What one policy checkpoint expects on the wire, as validated data (``checkpoint_specs/<name>.yaml``).

A checkpoint description names the observation keys, how each image is prepared, the layout and
frame of the state vector, the action chunk's shape, how many of its steps to execute, and the
post-processing that turns the model's actions into lilo's 7-D convention (metres and radians,
-1 open, +1 close). An image slot whose source is ``extras.<camera>_rgb`` asks the executor to render
that camera (``agentview``: the third-person view) for every request.

The conventions of the two stock LIBERO checkpoints, and the upstream file that defines each
(openpi at Physical-Intelligence/openpi, OpenVLA-OFT at moojink/openvla-oft, LIBERO at
Lifelong-Robot-Learning/LIBERO, robosuite at ARISE-Initiative/robosuite):

- Images. LIBERO renders ``agentview_image`` (third person) and ``robot0_eye_in_hand_image`` (wrist)
  at 256x256 (openpi ``examples/libero/main.py`` ``LIBERO_ENV_RESOLUTION``; OpenVLA-OFT
  ``experiments/robot/libero/run_libero_eval.py`` ``env_img_res``), upside down as MuJoCo's offscreen
  buffer is, and both pipelines turn them 180 degrees (``img[::-1, ::-1]``, "to match train
  preprocessing": openpi ``examples/libero/main.py``, OpenVLA-OFT ``experiments/robot/libero/
  libero_utils.py`` ``get_libero_image``): the models saw upright images. lilo renders upright, so
  ``rotate_180`` stays off. openpi resizes with padding to 224x224 uint8 on the client
  (``examples/libero/main.py``, ``openpi_client/image_tools.py`` ``resize_with_pad``); OpenVLA-OFT's
  server resizes any image that is not 224x224 itself (``experiments/robot/openvla_utils.py``
  ``prepare_images_for_vla``), so lilo sends its (H, W, 3) uint8 renders as they are.
- Keys. openpi LIBERO reads ``observation/image``, ``observation/wrist_image``, ``observation/state``,
  ``prompt`` (``src/openpi/policies/libero_policy.py`` ``LiberoInputs``); OpenVLA-OFT's server reads
  ``full_image``, every key containing ``wrist``, ``state`` and ``instruction`` (``vla-scripts/
  deploy.py``, ``experiments/robot/openvla_utils.py`` ``get_vla_action``).
- State (8,), float64: ``robot0_eef_pos`` (3, metres, LIBERO's world frame), the end-effector
  orientation as an axis-angle vector (3, radians; robosuite's ``quat2axisangle``), and
  ``robot0_gripper_qpos`` (2, the finger joints) (openpi ``examples/libero/main.py``, OpenVLA-OFT
  ``experiments/robot/libero/run_libero_eval.py`` ``prepare_observation``). LIBERO's world frame has
  the robot base at (-0.66, 0, 0.912) m with no rotation on its table scenes (``libero/libero/envs/
  robots/mounted_panda.py`` ``base_xpos_offset["table"]`` with the 1.0 m table of ``libero/libero/envs/
  problems/libero_tabletop_manipulation.py``; 0.912 m is the mounted Panda's base height), which is
  ``state_origin_m``. OpenVLA-OFT's server normalises the state with the checkpoint's statistics
  (``prismatic/vla/constants.py``: LIBERO proprio 8, ``BOUNDS_Q99``), so it travels raw.
- Actions (7,): end-effector position and rotation deltas for robosuite's ``OSC_POSE`` controller,
  which LIBERO builds with robosuite's default config (``libero/libero/envs/env_wrapper.py``,
  ``robosuite/controllers/config/osc_pose.json``: input clipped to [-1, 1], output 0.05 m and 0.5 rad
  per unit, deltas, rotations about the world axes), then the gripper. ``libero_osc_to_si`` turns
  them into lilo's metres and radians. openpi's LIBERO actions already use LIBERO's -1 = open,
  +1 = close and go to the environment unchanged (``examples/libero/main.py``); OpenVLA-OFT's gripper
  is RLDS 0 = close, 1 = open, mapped to [-1, 1], binarised and flipped (``experiments/robot/
  robot_utils.py`` ``normalize_gripper_action``, ``invert_gripper_action``; ``run_libero_eval.py``
  ``process_action``).
- Chunks. pi05_libero answers 10 steps (``src/openpi/training/config.py``, ``action_horizon=10``) of
  which the LIBERO client executes 5 before asking again (``examples/libero/main.py``
  ``replan_steps``); OpenVLA-OFT LIBERO answers 8 and executes all 8 open loop (``prismatic/vla/
  constants.py`` ``NUM_ACTIONS_CHUNK``, ``run_libero_eval.py`` ``num_open_loop_steps``).
- Stock checkpoints never answer an empty chunk: a skill driven by one runs until its step budget and
  the interpreter's verification decides.

Protocol facts beyond these: ``shared/research/vla_protocols.md``.
"""

from __future__ import annotations

import importlib.resources
from pathlib import Path
from typing import Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from lilo_dsl.textio import read_text
from runtime.interaction.policy import ACTION_DIM
from runtime.interaction.remote.errors import RemoteConfigError

Protocol = Literal["openpi", "openvla-oft"]

StateComponent = Literal[
    "ee_pos_obj_m",
    "ee_axisangle_obj_rad",
    "ee_quat_xyzw_obj",
    "T_obj_ee_flat16",
    "ee_pos_world_m",
    "ee_axisangle_world_rad",
    "ee_quat_xyzw_world",
    "T_world_ee_flat16",
    "gripper_m",
    "gripper_qpos_m",
]
"""Pieces of the state vector. In the reference object's frame (``Observation.T_obj_ee``, the LiLo
paper's object-centric proprio):

- ``ee_pos_obj_m`` (3): end-effector position, metres.
- ``ee_axisangle_obj_rad`` (3): end-effector orientation as an axis-angle vector, radians.
- ``ee_quat_xyzw_obj`` (4): the same orientation as a unit quaternion, xyzw.
- ``T_obj_ee_flat16`` (16): the whole (4, 4) pose, row-major.

The same four with ``world`` in place of ``obj`` read ``Observation.T_world_ee`` (the robot's own
proprio, what stock LIBERO checkpoints were trained on). And the gripper:

- ``gripper_m`` (1): gripper opening, metres.
- ``gripper_qpos_m`` (2): the two finger joints as LIBERO reports them, ``(+opening/2, -opening/2)``.
"""

STATE_WIDTHS: dict[str, int] = {
    "ee_pos_obj_m": 3,
    "ee_axisangle_obj_rad": 3,
    "ee_quat_xyzw_obj": 4,
    "T_obj_ee_flat16": 16,
    "ee_pos_world_m": 3,
    "ee_axisangle_world_rad": 3,
    "ee_quat_xyzw_world": 4,
    "T_world_ee_flat16": 16,
    "gripper_m": 1,
    "gripper_qpos_m": 2,
}

PostOp = Literal["gripper_01_to_pm1", "gripper_sign", "gripper_invert", "clip_pm1", "libero_osc_to_si"]
"""Action post-processing steps, applied in order to the executed rows:

- ``gripper_01_to_pm1``: gripper ``g -> 2 g - 1`` (RLDS 0 = close, 1 = open onto [-1, 1]).
- ``gripper_sign``: gripper ``g -> sign(g)`` (binarise).
- ``gripper_invert``: gripper ``g -> -g`` (RLDS +1 = open onto LIBERO's and lilo's -1 = open).
- ``clip_pm1``: every dimension clipped to [-1, 1].
- ``libero_osc_to_si``: the six motion dimensions clipped to [-1, 1] and scaled by
  :data:`LIBERO_OSC_UNITS` (normalised OSC_POSE deltas onto metres and radians).
"""

LIBERO_OSC_UNITS = (0.05, 0.05, 0.05, 0.5, 0.5, 0.5)
"""What one unit of a LIBERO action's motion dimensions is: metres (dx, dy, dz), then radians of the
axis-angle rotation (robosuite ``controllers/config/osc_pose.json``: ``output_max`` over ``input_max``).
lilo's world then limits one step to 0.05 m and 0.5 rad in norm, a LIBERO arm per component."""


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class ImageSlot(_Frozen):
    """One image in the request: where it comes from and how it is prepared before sending."""

    key: str = Field(min_length=1)
    source: str = Field(pattern=r"^(wrist_rgb|extras\.[A-Za-z_][A-Za-z0-9_]*)$")
    """``wrist_rgb`` or ``extras.<name>`` (an (H, W, 3) uint8 image in ``Observation.extras``)."""
    rotate_180: bool = False
    resize_with_pad: tuple[int, int] | None = None
    """Target (height, width): aspect-preserving bilinear resize onto a black canvas, as openpi's client."""


class ObservationMap(_Frozen):
    """How an :class:`~runtime.interaction.policy.Observation` becomes the request dict."""

    images: tuple[ImageSlot, ...] = Field(min_length=1)
    state_key: str = Field(min_length=1)
    state_layout: tuple[StateComponent, ...] = Field(min_length=1)
    state_dtype: Literal["float32", "float64"] = "float64"
    state_origin_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Where lilo's world origin (the robot base) sits in the frame the checkpoint's ``*_world_*`` state
    pieces were recorded in (no rotation between them): added to positions sent, taken off positions
    received."""
    instruction_key: str = Field(min_length=1)
    skill_key: str | None = None
    category_key: str | None = None
    world_pose_key: str | None = None
    """Key under which ``Observation.T_world_ee`` travels whole as a (4, 4) array (nil when absent)."""
    extras_key: str | None = None
    """Key under which the non-image ``Observation.extras`` travel as a map, or None to leave them out."""
    reset_key: str | None = None
    """Key of a bool, true on the first request after ``reset``; None where the protocol has no reset."""

    @property
    def state_width(self) -> int:
        """Length of the state vector."""
        return sum(STATE_WIDTHS[c] for c in self.state_layout)

    @model_validator(mode="after")
    def _keys_distinct(self) -> ObservationMap:
        keys = [s.key for s in self.images] + [self.state_key, self.instruction_key]
        optional = (self.skill_key, self.category_key, self.world_pose_key, self.extras_key, self.reset_key)
        keys += [k for k in optional if k]
        duplicated = sorted({k for k in keys if keys.count(k) > 1})
        if duplicated:
            raise ValueError(f"observation keys used twice: {duplicated}")
        if len(set(self.state_layout)) != len(self.state_layout):
            raise ValueError(f"state_layout repeats a component: {list(self.state_layout)}")
        return self


class ActionSpec(_Frozen):
    """The action chunk the server must answer and the part of it lilo executes."""

    horizon: int = Field(ge=1)
    dim: int = Field(ge=1)
    execute: int = Field(ge=1)
    """How many leading steps of each chunk to execute before asking again."""
    variable_horizon: bool = False
    """Whether any chunk of 0 to ``horizon`` steps is valid, 0 meaning "skill finished" (lilo's servers)."""
    postprocess: tuple[PostOp, ...] = ()

    @model_validator(mode="after")
    def _consistent(self) -> ActionSpec:
        if self.dim != ACTION_DIM:
            raise ValueError(f"dim must be {ACTION_DIM}: lilo executes 7-D end-effector actions")
        if self.execute > self.horizon:
            raise ValueError(f"execute ({self.execute}) exceeds horizon ({self.horizon})")
        return self


class Checkpoint(_Frozen):
    """One checkpoint's wire contract."""

    name: str = Field(pattern=r"^[a-z0-9][a-z0-9._-]*$")
    description: str
    protocols: tuple[Protocol, ...] = Field(min_length=1)
    stats_key: str | None = None
    """The normalisation statistics the server applies, which the state slot's meaning must match."""
    observation: ObservationMap
    actions: ActionSpec


def shipped_checkpoints() -> list[str]:
    """Names of the checkpoint descriptions shipped in ``checkpoint_specs/``."""
    folder = importlib.resources.files("runtime.interaction.remote") / "checkpoint_specs"
    return sorted(p.name.removesuffix(".yaml") for p in folder.iterdir() if p.name.endswith(".yaml"))


def load_checkpoint(name_or_path: str) -> Checkpoint:
    """A shipped checkpoint by name (``openpi-pi05-libero``) or one described in a YAML file.

    Raises:
        RemoteConfigError: no such checkpoint, unreadable YAML, or a description that fails validation
            (the message names the file and every offending field).
    """
    if name_or_path.endswith((".yaml", ".yml")) or "/" in name_or_path:
        path = Path(name_or_path)
        try:
            text = read_text(path)
        except UnicodeDecodeError as exc:
            raise RemoteConfigError(f"{path}: cannot read checkpoint description: {exc}") from exc
        except OSError as exc:
            raise RemoteConfigError(f"{path}: cannot read checkpoint description: {exc.strerror}") from exc
        where = str(path)
    else:
        resource = (
            importlib.resources.files("runtime.interaction.remote")
            / "checkpoint_specs"
            / f"{name_or_path}.yaml"
        )
        if not resource.is_file():
            known = ", ".join(shipped_checkpoints())
            raise RemoteConfigError(f"unknown checkpoint {name_or_path!r} (shipped: {known})")
        text = resource.read_text(encoding="utf-8")
        where = f"checkpoint_specs/{name_or_path}.yaml"
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise RemoteConfigError(f"{where}: not valid YAML: {exc}") from exc
    try:
        return Checkpoint.model_validate(data)
    except ValidationError as exc:
        problems = "; ".join(
            f"{'.'.join(str(p) for p in err['loc']) or '<root>'}: {err['msg']}" for err in exc.errors()
        )
        raise RemoteConfigError(f"{where}: invalid checkpoint description: {problems}") from exc
