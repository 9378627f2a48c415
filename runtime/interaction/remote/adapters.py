"""Observation and action adapters: lilo's :class:`Observation` to a checkpoint's request dict and back,
and a server's action chunk to the validated, post-processed (k, 7) float64 rows lilo executes.

Kept apart from the transports: the same checkpoint description drives the HTTP and websocket clients
and the loopback servers.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from runtime.interaction.policy import FloatArray, ImageArray, Observation
from runtime.interaction.remote.checkpoints import (
    LIBERO_OSC_UNITS,
    STATE_WIDTHS,
    ActionSpec,
    Checkpoint,
    ImageSlot,
)
from runtime.interaction.remote.errors import ProtocolError, RemoteConfigError

GRIPPER = 6
"""Index of the gripper command in a 7-D action."""


def resize_with_pad(image: ImageArray, height: int, width: int) -> ImageArray:
    """``image`` (H, W, 3) uint8 scaled to fit (height, width), bilinear, centred on black (openpi's way).

    An image already of the target size is returned unchanged.
    """
    h, w = image.shape[:2]
    if (h, w) == (height, width):
        return image
    from PIL import Image  # imported here: only checkpoints that resize need Pillow

    ratio = max(w / width, h / height)
    new_h, new_w = int(h / ratio), int(w / ratio)
    resized = np.asarray(Image.fromarray(image).resize((new_w, new_h), resample=Image.Resampling.BILINEAR))
    out = np.zeros((height, width, 3), dtype=np.uint8)
    top, left = (height - new_h) // 2, (width - new_w) // 2
    out[top : top + new_h, left : left + new_w] = resized
    return out


def _check_image(image: Any, what: str) -> ImageArray:
    if not isinstance(image, np.ndarray) or image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
        got = f"{image.dtype} {image.shape}" if isinstance(image, np.ndarray) else type(image).__name__
        raise ProtocolError(f"{what} must be an (H, W, 3) uint8 image, got {got}")
    return image


def _source_image(obs: Observation, slot: ImageSlot) -> ImageArray:
    if slot.source == "wrist_rgb":
        return _check_image(obs.wrist_rgb, "Observation.wrist_rgb")
    name = slot.source.removeprefix("extras.")
    if name not in obs.extras:
        raise ProtocolError(f"image slot {slot.key!r} needs Observation.extras[{name!r}], which is absent")
    return _check_image(obs.extras[name], f"Observation.extras[{name!r}]")


def _pose_pieces(frame: str, T: FloatArray) -> dict[str, FloatArray]:
    rotation = Rotation.from_matrix(T[:3, :3])
    return {
        f"ee_pos_{frame}_m": T[:3, 3],
        f"ee_axisangle_{frame}_rad": rotation.as_rotvec(),
        f"ee_quat_xyzw_{frame}": rotation.as_quat(),
        f"T_{frame}_ee_flat16": T.reshape(16),
    }


def _check_pose(pose: Any, what: str) -> FloatArray:
    T: FloatArray = np.asarray(pose, dtype=np.float64)
    if T.shape != (4, 4) or not np.isfinite(T).all():
        raise ProtocolError(f"{what} must be a finite (4, 4) pose, got shape {T.shape}")
    return T


def _state(layout: tuple[str, ...], obs: Observation, origin_m: tuple[float, float, float]) -> FloatArray:
    pieces = _pose_pieces("obj", _check_pose(obs.T_obj_ee, "Observation.T_obj_ee"))
    if any("world" in c for c in layout):
        if obs.T_world_ee is None:
            raise ProtocolError(f"state layout {list(layout)} needs Observation.T_world_ee, which is None")
        T_state_ee = _check_pose(obs.T_world_ee, "Observation.T_world_ee").copy()
        T_state_ee[:3, 3] += origin_m
        pieces.update(_pose_pieces("world", T_state_ee))
    g = float(obs.gripper)
    if not np.isfinite(g):
        raise ProtocolError(f"Observation.gripper must be finite, got {g}")
    pieces["gripper_m"] = np.array([g])
    pieces["gripper_qpos_m"] = np.array([g / 2.0, -g / 2.0])
    return np.concatenate([pieces[c] for c in layout]).astype(np.float64)


def encode_observation(
    checkpoint: Checkpoint, obs: Observation, *, first_after_reset: bool
) -> dict[str, Any]:
    """The request dict for ``obs`` in ``checkpoint``'s keys and conventions.

    Raises:
        ProtocolError: ``obs`` lacks something the checkpoint needs or has the wrong shape or dtype.
    """
    spec = checkpoint.observation
    request: dict[str, Any] = {}
    for slot in spec.images:
        image = _source_image(obs, slot)
        if slot.rotate_180:
            image = image[::-1, ::-1]
        if slot.resize_with_pad is not None:
            image = resize_with_pad(np.ascontiguousarray(image), *slot.resize_with_pad)
        request[slot.key] = image
    request[spec.state_key] = _state(spec.state_layout, obs, spec.state_origin_m).astype(spec.state_dtype)
    request[spec.instruction_key] = obs.instruction
    if spec.skill_key:
        request[spec.skill_key] = obs.skill
    if spec.category_key:
        request[spec.category_key] = obs.category
    if spec.world_pose_key:
        world = obs.T_world_ee
        request[spec.world_pose_key] = None if world is None else _check_pose(world, "Observation.T_world_ee")
    if spec.extras_key:
        image_extras = {s.source.removeprefix("extras.") for s in spec.images}
        request[spec.extras_key] = {k: v for k, v in obs.extras.items() if k not in image_extras}
    if spec.reset_key:
        request[spec.reset_key] = first_after_reset
    return request


def _has_pose(layout: set[str], frame: str) -> bool:
    return f"T_{frame}_ee_flat16" in layout or (
        f"ee_pos_{frame}_m" in layout
        and bool(layout & {f"ee_axisangle_{frame}_rad", f"ee_quat_xyzw_{frame}"})
    )


def _pose_from(parts: dict[str, FloatArray], frame: str) -> FloatArray | None:
    """The (4, 4) pose in ``frame`` rebuilt from decoded state pieces, or None if they lack it."""
    if f"T_{frame}_ee_flat16" in parts:
        return parts[f"T_{frame}_ee_flat16"].reshape(4, 4).copy()
    if not _has_pose(set(parts), frame):
        return None
    T = np.eye(4)
    T[:3, 3] = parts[f"ee_pos_{frame}_m"]
    rotvec = parts.get(f"ee_axisangle_{frame}_rad")
    rotation = (
        Rotation.from_rotvec(rotvec)
        if rotvec is not None
        else Rotation.from_quat(parts[f"ee_quat_xyzw_{frame}"])
    )
    T[:3, :3] = rotation.as_matrix()
    return T


def cameras(checkpoint: Checkpoint) -> tuple[str, ...]:
    """The cameras a checkpoint's image slots ask to be rendered: ``extras.<camera>_rgb`` names one."""
    images = checkpoint.observation.images
    extras = [s.source.removeprefix("extras.") for s in images if s.source.startswith("extras.")]
    return tuple(dict.fromkeys(n.removesuffix("_rgb") for n in extras if n.endswith("_rgb")))


def check_servable(checkpoint: Checkpoint) -> None:
    """Raise :class:`RemoteConfigError` unless a server can rebuild an Observation from its requests."""
    layout: set[str] = set(checkpoint.observation.state_layout)
    if not _has_pose(layout, "obj") or not layout & {"gripper_m", "gripper_qpos_m"}:
        raise RemoteConfigError(
            f"{checkpoint.name}: its state layout does not determine T_obj_ee and the gripper"
        )
    if not any(s.source == "wrist_rgb" for s in checkpoint.observation.images):
        raise RemoteConfigError(f"{checkpoint.name}: no image slot carries the wrist image")


def _field(request: Mapping[str, Any], key: str, kind: type | tuple[type, ...]) -> Any:
    if key not in request:
        raise ProtocolError(f"request lacks key {key!r} (has {sorted(map(str, request))})")
    value = request[key]
    if not isinstance(value, kind):
        raise ProtocolError(f"request key {key!r} has type {type(value).__name__}")
    return value


def decode_observation(checkpoint: Checkpoint, request: Any) -> tuple[Observation, bool]:
    """The Observation a server rebuilds from a request, and whether the request asks for a reset.

    Raises:
        ProtocolError: missing keys, wrong types, shapes or dtypes.
    """
    if not isinstance(request, Mapping):
        raise ProtocolError(f"request must be a map, got {type(request).__name__}")
    spec = checkpoint.observation
    images: dict[str, ImageArray] = {}
    for slot in spec.images:
        image = _check_image(_field(request, slot.key, np.ndarray), f"request key {slot.key!r}")
        images[slot.source] = np.array(image[::-1, ::-1] if slot.rotate_180 else image)
    state = _field(request, spec.state_key, np.ndarray)
    if state.dtype.kind != "f" or state.shape != (spec.state_width,) or not np.isfinite(state).all():
        raise ProtocolError(
            f"request key {spec.state_key!r} must be a finite float ({spec.state_width},) vector, "
            f"got {state.dtype} {state.shape}"
        )
    parts: dict[str, FloatArray] = {}
    offset = 0
    for component in spec.state_layout:
        width = STATE_WIDTHS[component]
        parts[component] = state[offset : offset + width].astype(np.float64)
        offset += width
    T_obj_ee = _pose_from(parts, "obj")
    if T_obj_ee is None:
        raise RemoteConfigError(f"{checkpoint.name}: its state layout does not determine T_obj_ee")
    T_world_ee = _pose_from(parts, "world")
    if T_world_ee is not None:
        T_world_ee[:3, 3] -= spec.state_origin_m
    if spec.world_pose_key:
        world = _field(request, spec.world_pose_key, (np.ndarray, type(None)))
        if world is not None:
            T_world_ee = _check_pose(world, f"request key {spec.world_pose_key!r}").copy()
    gripper = parts["gripper_m"][0] if "gripper_m" in parts else parts["gripper_qpos_m"][0] * 2.0
    extras: dict[str, Any] = dict(_field(request, spec.extras_key, dict)) if spec.extras_key else {}
    extras.update({s.removeprefix("extras."): img for s, img in images.items() if s != "wrist_rgb"})
    obs = Observation(
        wrist_rgb=images["wrist_rgb"],
        T_obj_ee=T_obj_ee,
        gripper=float(gripper),
        instruction=_field(request, spec.instruction_key, str),
        skill=_field(request, spec.skill_key, str) if spec.skill_key else "",
        category=_field(request, spec.category_key, str) if spec.category_key else "",
        extras=extras,
        T_world_ee=T_world_ee,
    )
    return obs, bool(_field(request, spec.reset_key, bool)) if spec.reset_key else False


def check_chunk(spec: ActionSpec, actions: Any) -> FloatArray:
    """A float64 copy of a received (H, D) chunk after checking it against ``spec``.

    Raises:
        ProtocolError: not an array, not floating point, wrong shape, or non-finite values.
    """
    if not isinstance(actions, np.ndarray):
        raise ProtocolError(f"actions must be an array, got {type(actions).__name__}")
    if actions.dtype.kind != "f":
        raise ProtocolError(f"actions must be floating point, got dtype {actions.dtype}")
    horizon_ok = actions.ndim == 2 and (
        0 <= actions.shape[0] <= spec.horizon if spec.variable_horizon else actions.shape[0] == spec.horizon
    )
    if not horizon_ok or actions.shape[1] != spec.dim:
        wanted = (
            f"(0..{spec.horizon}, {spec.dim})" if spec.variable_horizon else f"({spec.horizon}, {spec.dim})"
        )
        raise ProtocolError(f"actions must have shape {wanted}, got {actions.shape}")
    if not np.isfinite(actions).all():
        raise ProtocolError("actions contain NaN or infinity")
    return np.array(actions, dtype=np.float64)


def executed_rows(spec: ActionSpec, chunk: FloatArray) -> FloatArray:
    """The first ``spec.execute`` rows of a checked chunk, post-processed into lilo's convention (k, 7)."""
    rows = chunk[: spec.execute].copy()
    for op in spec.postprocess:
        if op == "gripper_01_to_pm1":
            rows[:, GRIPPER] = 2.0 * rows[:, GRIPPER] - 1.0
        elif op == "gripper_sign":
            rows[:, GRIPPER] = np.sign(rows[:, GRIPPER])
        elif op == "gripper_invert":
            rows[:, GRIPPER] = -rows[:, GRIPPER]
        elif op == "libero_osc_to_si":
            rows[:, :GRIPPER] = np.clip(rows[:, :GRIPPER], -1.0, 1.0) * LIBERO_OSC_UNITS
        else:
            np.clip(rows, -1.0, 1.0, out=rows)
    return rows


def wire_actions(spec: ActionSpec, actions: FloatArray) -> FloatArray:
    """A server's inverse of :func:`executed_rows`: lilo-convention actions (H, 7) in the checkpoint's.

    ``gripper_sign`` and ``clip_pm1`` are left as they are (lilo's grippers are already -1 or +1);
    ``libero_osc_to_si`` divides by the units (motions beyond one unit cannot be expressed).

    Raises:
        ProtocolError: the chunk's shape does not fit ``spec``.
    """
    out = check_chunk(spec, np.asarray(actions, dtype=np.float64))
    for op in reversed(spec.postprocess):
        if op == "gripper_01_to_pm1":
            out[:, GRIPPER] = (out[:, GRIPPER] + 1.0) / 2.0
        elif op == "gripper_invert":
            out[:, GRIPPER] = -out[:, GRIPPER]
        elif op == "libero_osc_to_si":
            out[:, :GRIPPER] /= LIBERO_OSC_UNITS
    return out
