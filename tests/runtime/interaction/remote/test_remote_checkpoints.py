"""Checkpoint descriptions and the observation/action adapters they drive."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from remote_doubles import observation, pose
from scipy.spatial.transform import Rotation

from runtime.interaction.policy import Observation
from runtime.interaction.remote.adapters import (
    cameras,
    check_chunk,
    check_servable,
    decode_observation,
    encode_observation,
    executed_rows,
    resize_with_pad,
    wire_actions,
)
from runtime.interaction.remote.checkpoints import load_checkpoint, shipped_checkpoints
from runtime.interaction.remote.errors import ProtocolError, RemoteConfigError

LIBERO = ("openvla-oft-libero", "openpi-pi05-libero")
SHIPPED = Path(__file__).resolve().parents[4] / "runtime/interaction/remote/checkpoint_specs"


def test_shipped_checkpoints_load() -> None:
    assert {"lilo-embedded", *LIBERO} <= set(shipped_checkpoints())
    for name in shipped_checkpoints():
        assert load_checkpoint(name).name == name


def test_shipped_contracts_match_the_upstream_servers() -> None:
    oft, pi05 = (load_checkpoint(n) for n in LIBERO)
    assert (oft.actions.horizon, oft.actions.execute, oft.observation.state_width) == (8, 8, 8)
    assert [s.key for s in oft.observation.images] == ["full_image", "wrist_image"]
    assert (pi05.actions.horizon, pi05.actions.execute, pi05.observation.state_width) == (10, 5, 8)
    assert pi05.observation.instruction_key == "prompt" and pi05.actions.postprocess == ("libero_osc_to_si",)
    assert oft.actions.postprocess[-1] == "libero_osc_to_si"
    for ckpt in (oft, pi05):
        assert ckpt.observation.state_origin_m == (-0.66, 0.0, 0.912)  # LIBERO's robot base
        assert cameras(ckpt) == ("agentview",)
    assert cameras(load_checkpoint("lilo-embedded")) == ()


def test_unknown_checkpoint_names_the_shipped_ones() -> None:
    with pytest.raises(RemoteConfigError, match=r"unknown checkpoint 'nope' \(shipped: .*lilo-embedded"):
        load_checkpoint("nope")


def _write(tmp_path: Path, **changes: object) -> str:
    data = yaml.safe_load((SHIPPED / "openvla-oft-libero.yaml").read_text())
    for dotted, value in changes.items():
        *parents, leaf = dotted.split("__")
        node = data
        for p in parents:
            node = node[p]
        node[leaf] = value
    path = tmp_path / "ckpt.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"actions__execute": 9}, r"actions: Value error, execute \(9\) exceeds horizon \(8\)"),
        ({"actions__dim": 14}, "dim must be 7"),
        ({"actions__postprocess": ["gripper_twist"]}, r"actions\.postprocess\.0: Input should be"),
        ({"observation__state_key": "full_image"}, r"observation keys used twice: \['full_image'\]"),
        ({"observation__state_layout": ["ee_pos_obj_m", "joint_rad"]}, r"observation\.state_layout\.1"),
        ({"observation__images": [{"key": "x", "source": "head_rgb"}]}, "should match pattern"),
        ({"protocols": ["grpc"]}, r"protocols\.0"),
        ({"colour": "blue"}, "colour: Extra inputs are not permitted"),
    ],
)
def test_invalid_descriptions_name_the_file_and_field(
    tmp_path: Path, changes: dict[str, object], message: str
) -> None:
    path = _write(tmp_path, **changes)
    with pytest.raises(RemoteConfigError, match=message) as info:
        load_checkpoint(path)
    assert str(info.value).startswith(f"{path}: invalid checkpoint description")


def test_unreadable_files_are_checkpoint_errors(tmp_path: Path) -> None:
    with pytest.raises(RemoteConfigError, match="cannot read"):
        load_checkpoint(str(tmp_path / "missing.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(RemoteConfigError, match="not valid YAML"):
        load_checkpoint(str(bad))


def test_libero_request_layout() -> None:
    obs = observation(3, size=256, agentview_rgb=np.full((256, 256, 3), 9, np.uint8))
    request = encode_observation(load_checkpoint("openvla-oft-libero"), obs, first_after_reset=True)
    assert list(request) == ["full_image", "wrist_image", "state", "instruction"]
    assert request["full_image"].shape == (256, 256, 3) and (request["full_image"] == 9).all()
    state = request["state"]
    assert state.dtype == np.float64 and state.shape == (8,)
    assert obs.T_world_ee is not None
    # LIBERO's world frame: the robot base at (-0.66, 0, 0.912) m, axes as lilo's.
    np.testing.assert_allclose(state[:3], obs.T_world_ee[:3, 3] + [-0.66, 0.0, 0.912])
    np.testing.assert_allclose(
        Rotation.from_rotvec(state[3:6]).as_matrix(), obs.T_world_ee[:3, :3], atol=1e-12
    )
    np.testing.assert_allclose(state[6:], [obs.gripper / 2, -obs.gripper / 2])

    pi05 = encode_observation(load_checkpoint("openpi-pi05-libero"), obs, first_after_reset=False)
    assert pi05["observation/image"].shape == (224, 224, 3) and pi05["observation/wrist_image"].shape == (
        224,
        224,
        3,
    )
    assert pi05["prompt"] == obs.instruction


def test_missing_inputs_are_protocol_errors() -> None:
    oft = load_checkpoint("openvla-oft-libero")
    with pytest.raises(ProtocolError, match=r"needs Observation.extras\['agentview_rgb'\]"):
        encode_observation(oft, observation(), first_after_reset=True)
    blind = replace(observation(agentview_rgb=np.zeros((8, 8, 3), np.uint8)), T_world_ee=None)
    with pytest.raises(ProtocolError, match=r"needs Observation\.T_world_ee, which is None"):
        encode_observation(oft, blind, first_after_reset=True)


def test_bad_observations_are_protocol_errors() -> None:
    ckpt = load_checkpoint("lilo-embedded")
    good = observation()
    bad_image = Observation(good.wrist_rgb.astype(np.float32), good.T_obj_ee, 0.0, "i", "s", "c")
    with pytest.raises(ProtocolError, match=r"wrist_rgb must be an \(H, W, 3\) uint8 image, got float32"):
        encode_observation(ckpt, bad_image, first_after_reset=True)
    bad_pose = Observation(good.wrist_rgb, np.eye(3), 0.0, "i", "s", "c")
    with pytest.raises(ProtocolError, match=r"finite \(4, 4\) pose"):
        encode_observation(ckpt, bad_pose, first_after_reset=True)


def test_resize_with_pad_keeps_aspect_on_black() -> None:
    image = np.full((100, 200, 3), 200, np.uint8)
    out = resize_with_pad(image, 224, 224)
    assert out.shape == (224, 224, 3)
    assert (out[:56] == 0).all() and (out[-56:] == 0).all()
    assert (out[56:168] == 200).all()
    same = np.zeros((224, 224, 3), np.uint8)
    assert resize_with_pad(same, 224, 224) is same


OBJECT_AND_WORLD = [
    "ee_pos_obj_m",
    "ee_quat_xyzw_obj",
    "gripper_qpos_m",
    "ee_pos_world_m",
    "ee_axisangle_world_rad",
]


@pytest.mark.parametrize("name", ["lilo-embedded", "object-and-world"])
def test_server_rebuilds_the_observation(name: str, tmp_path: Path) -> None:
    if name == "lilo-embedded":
        ckpt = load_checkpoint(name)
    else:
        ckpt = load_checkpoint(_write(tmp_path, observation__state_layout=OBJECT_AND_WORLD))
    obs = observation(
        5, agentview_rgb=np.ones((32, 32, 3), np.uint8), held_category="bowl", goal=pose(1, 2, 3)
    )
    back, reset = decode_observation(ckpt, encode_observation(ckpt, obs, first_after_reset=True))
    np.testing.assert_allclose(back.T_obj_ee, obs.T_obj_ee, atol=1e-12)
    assert back.T_world_ee is not None and obs.T_world_ee is not None
    np.testing.assert_allclose(back.T_world_ee, obs.T_world_ee, atol=1e-12)
    assert back.gripper == pytest.approx(obs.gripper)
    np.testing.assert_array_equal(back.wrist_rgb, obs.wrist_rgb)
    assert back.instruction == obs.instruction
    if name == "lilo-embedded":
        assert reset is True
        assert (back.skill, back.category, back.extras["held_category"]) == ("pick", "black_bowl", "bowl")
        np.testing.assert_array_equal(back.extras["goal"], pose(1, 2, 3))
    else:
        assert reset is False and back.skill == ""
        np.testing.assert_array_equal(back.extras["agentview_rgb"], obs.extras["agentview_rgb"])


def test_server_rejects_bad_requests() -> None:
    ckpt = load_checkpoint("lilo-embedded")
    request = encode_observation(ckpt, observation(), first_after_reset=False)
    with pytest.raises(ProtocolError, match="request lacks key 'prompt'"):
        decode_observation(ckpt, {k: v for k, v in request.items() if k != "prompt"})
    with pytest.raises(ProtocolError, match=r"finite float \(17,\) vector, got float64 \(8,\)"):
        decode_observation(ckpt, {**request, "observation/state": np.zeros(8)})
    with pytest.raises(ProtocolError, match="request must be a map"):
        decode_observation(ckpt, [1, 2])


@pytest.mark.parametrize("layout", [["ee_pos_obj_m", "gripper_m"], ["T_world_ee_flat16", "gripper_m"]])
def test_unservable_layouts_are_refused(tmp_path: Path, layout: list[str]) -> None:
    ckpt = load_checkpoint(_write(tmp_path, observation__state_layout=layout))
    with pytest.raises(RemoteConfigError, match="does not determine T_obj_ee"):
        check_servable(ckpt)
    obs = observation(agentview_rgb=np.zeros((8, 8, 3), np.uint8))
    with pytest.raises(RemoteConfigError, match="does not determine T_obj_ee"):
        decode_observation(ckpt, encode_observation(ckpt, obs, first_after_reset=True))


def test_oft_gripper_post_processing_and_its_inverse() -> None:
    spec = load_checkpoint("openvla-oft-libero").actions
    raw = np.zeros((8, 7))
    raw[:, 6] = [0.0, 0.2, 0.49, 0.51, 0.9, 1.0, 0.0, 1.0]  # RLDS: 0 close, 1 open
    raw[:, :6] = [0.2, -0.4, 1.0, 0.1, 0.0, -2.0]  # normalised OSC deltas; -2 is clipped to -1
    rows = executed_rows(spec, check_chunk(spec, raw))
    np.testing.assert_array_equal(rows[:, 6], [1, 1, 1, -1, -1, -1, 1, -1])  # lilo: +1 close, -1 open
    np.testing.assert_allclose(rows[:, :6], np.tile([0.01, -0.02, 0.05, 0.05, 0.0, -0.5], (8, 1)))
    lilo = np.zeros((8, 7))
    lilo[:, 6] = [-1, 1, -1, 1, -1, 1, -1, 1]
    lilo[:, :3] = [0.01, -0.03, 0.002]
    np.testing.assert_allclose(executed_rows(spec, wire_actions(spec, lilo)), lilo)


def test_openpi_libero_executes_the_first_five_of_ten_in_metres_and_radians() -> None:
    spec = load_checkpoint("openpi-pi05-libero").actions
    raw = np.linspace(-1.0, 1.0, 70, dtype=np.float32).reshape(10, 7)
    rows = executed_rows(spec, check_chunk(spec, raw))
    assert rows.dtype == np.float64 and rows.shape == (5, 7)
    np.testing.assert_allclose(rows[:, :3], raw[:5, :3] * 0.05, rtol=1e-6)  # 1 unit = 0.05 m
    np.testing.assert_allclose(rows[:, 3:6], raw[:5, 3:6] * 0.5, rtol=1e-6)  # 1 unit = 0.5 rad
    np.testing.assert_array_equal(rows[:, 6], raw[:5, 6])  # LIBERO's gripper is lilo's: unchanged


@pytest.mark.parametrize(
    ("actions", "message"),
    [
        (np.zeros((9, 7)), r"shape \(10, 7\), got \(9, 7\)"),
        (np.zeros((10, 8)), r"shape \(10, 7\), got \(10, 8\)"),
        (np.zeros(70), r"shape \(10, 7\), got \(70,\)"),
        (np.zeros((10, 7), np.int64), "floating point, got dtype int64"),
        (np.full((10, 7), np.nan), "NaN or infinity"),
        ([[0.0] * 7] * 10, "must be an array, got list"),
    ],
)
def test_chunk_violations(actions: object, message: str) -> None:
    with pytest.raises(ProtocolError, match=message):
        check_chunk(load_checkpoint("openpi-pi05-libero").actions, actions)


def test_variable_horizon_accepts_short_and_empty_chunks() -> None:
    spec = load_checkpoint("lilo-embedded").actions
    assert check_chunk(spec, np.zeros((0, 7))).shape == (0, 7)
    assert executed_rows(spec, check_chunk(spec, np.zeros((3, 7)))).shape == (3, 7)
    with pytest.raises(ProtocolError, match=r"\(0\.\.16, 7\)"):
        check_chunk(spec, np.zeros((17, 7)))


def test_rotated_slots_travel_flipped_and_come_back_upright(tmp_path: Path) -> None:
    images = [
        {"key": "full_image", "source": "extras.agentview_rgb"},
        {"key": "wrist_image", "source": "wrist_rgb", "rotate_180": True},
    ]
    ckpt = load_checkpoint(
        _write(tmp_path, observation__images=images, observation__state_layout=OBJECT_AND_WORLD)
    )
    obs = observation(4, agentview_rgb=np.zeros((8, 8, 3), np.uint8))
    request = encode_observation(ckpt, obs, first_after_reset=True)
    np.testing.assert_array_equal(request["wrist_image"], obs.wrist_rgb[::-1, ::-1])
    back, _ = decode_observation(ckpt, request)
    np.testing.assert_array_equal(back.wrist_rgb, obs.wrist_rgb)
