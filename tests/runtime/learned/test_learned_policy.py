"""The learned policy behind the SkillPolicy protocol: what it reads, how it says done, its checkpoints,
and the ``--policy learned[:PATH]`` names of ``lilo run`` and ``lilo serve``."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch
from learned_demos import tiny_checkpoint

from lilo_dsl.cli import main
from runtime.embodied import make_policy
from runtime.errors import WorldUnavailable
from runtime.geometry import R_FACE_DOWN, make_pose, rot_z
from runtime.interaction.observation import NO_IMAGE
from runtime.interaction.policy import Observation, SkillPolicy
from runtime.interaction.remote.checkpoints import load_checkpoint as load_wire_checkpoint
from runtime.interaction.remote.openpi import OpenPIClient
from runtime.interaction.remote.openvla_oft import OpenVLAOFTClient
from runtime.interaction.remote.servers import make_server
from runtime.interaction.remote.transport import ClientSettings
from runtime.learned.checkpoint import FORMAT, CheckpointError, load_checkpoint
from runtime.learned.policy import SHIPPED, LearnedPolicy, ObservationError, checkpoint_path

SETTINGS = ClientSettings(connect_timeout_s=5.0, call_timeout_s=5.0, connect_attempts=3)


def _observation(seed: int = 0, **changes: object) -> Observation:
    rng = np.random.default_rng(seed)
    T_world_obj = make_pose(rot_z(0.7), [0.5, 0.0, 0.0])
    T_obj_ee = make_pose(R_FACE_DOWN, [0.01, -0.02, 0.12])
    obs = Observation(
        wrist_rgb=rng.integers(0, 255, size=(128, 128, 3), dtype=np.uint8),
        T_obj_ee=T_obj_ee,
        gripper=0.08,
        instruction="pick up the black bowl",
        skill="pick",
        category="black_bowl",
        extras={"held_category": "plate", "reference_tip_rad": 0.0, "release_offset_m": (0.0, 0.0, 0.0)},
        T_world_ee=T_world_obj @ T_obj_ee,
    )
    return replace(obs, **changes)  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def saved(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("ckpt") / "tiny.pt"
    tiny_checkpoint().save(path)
    return path


def test_it_is_a_skill_policy_answering_a_world_frame_chunk() -> None:
    policy = LearnedPolicy(tiny_checkpoint(remaining_bias=7))
    assert isinstance(policy, SkillPolicy)
    policy.reset("pick up the black bowl")
    chunk = policy.act(_observation())
    assert chunk.shape == (8, 7) and np.all(np.isfinite(chunk)) and np.all(np.abs(chunk[:, 6]) <= 1.0)


def test_it_refuses_an_observation_without_a_wrist_image() -> None:
    policy = LearnedPolicy(tiny_checkpoint())
    policy.reset("pick up the black bowl")
    with pytest.raises(ObservationError, match=r"needs the \(H, W, 3\) wrist image.*shape \(0, 0, 3\)"):
        policy.act(_observation(wrist_rgb=NO_IMAGE))
    with pytest.raises(ObservationError, match="T_world_ee"):
        policy.act(_observation(T_world_ee=None))


def test_privileged_extras_and_the_category_do_not_change_its_actions() -> None:
    policy = LearnedPolicy(tiny_checkpoint(remaining_bias=7))
    base = policy.act(_observation())
    other = _observation(
        extras={"held_category": "ketchup", "reference_tip_rad": 1.2, "release_offset_m": (0.1, 0.2, 0.0)},
        category="moka_pot",
    )
    np.testing.assert_array_equal(policy.act(other), base)
    np.testing.assert_array_equal(policy.act(_observation(extras={})), base)


def test_what_it_reads_changes_its_actions() -> None:
    policy = LearnedPolicy(tiny_checkpoint(remaining_bias=7))
    base = policy.act(_observation())
    assert not np.allclose(policy.act(_observation(seed=1)), base)  # the image
    assert not np.allclose(policy.act(_observation(gripper=0.02)), base)
    assert not np.allclose(policy.act(_observation(instruction="put the black bowl on the plate")), base)


def test_its_actions_are_object_centric() -> None:
    """The same object-frame view under another world yaw of the object: the world actions turn with it."""
    policy = LearnedPolicy(tiny_checkpoint(remaining_bias=7))
    obs = _observation()
    turned = replace(obs, T_world_ee=make_pose(rot_z(1.1), [0.0, 0.0, 0.0]) @ obs.T_world_ee)
    a, b = policy.act(obs), policy.act(turned)
    R = rot_z(1.1)
    np.testing.assert_allclose(b[:, :3], a[:, :3] @ R.T, atol=1e-9)
    np.testing.assert_allclose(b[:, 3:6], a[:, 3:6] @ R.T, atol=1e-9)
    np.testing.assert_array_equal(b[:, 6], a[:, 6])


def test_the_done_head_ends_the_skill_and_reset_starts_again() -> None:
    policy = LearnedPolicy(tiny_checkpoint(remaining_bias=2))
    policy.reset("pick up the black bowl")
    assert policy.act(_observation()).shape == (3, 7)  # three actions remained: those, then done
    assert policy.act(_observation()).shape == (0, 7)
    policy.reset("pick up the black bowl")
    assert policy.act(_observation()).shape == (3, 7)


def test_a_saved_checkpoint_loads_to_identical_actions(saved: Path) -> None:
    original = LearnedPolicy(tiny_checkpoint())
    loaded = load_checkpoint(saved)
    assert loaded.vocab == original.checkpoint.vocab and loaded.config == original.checkpoint.config
    assert loaded.meta == {"seed": 0}
    reloaded = LearnedPolicy(loaded)
    for seed in range(3):
        original.reset("x")
        reloaded.reset("x")
        np.testing.assert_array_equal(reloaded.act(_observation(seed)), original.act(_observation(seed)))


def test_bad_checkpoint_files_are_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(CheckpointError, match="no such checkpoint file"):
        load_checkpoint(tmp_path / "missing.pt")
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"\x00not a checkpoint" * 10)
    with pytest.raises(CheckpointError, match="not a readable torch checkpoint"):
        load_checkpoint(garbage)
    other = tmp_path / "other.pt"
    torch.save({"state_dict": {}}, other)
    with pytest.raises(CheckpointError, match=f"not a lilo learned-policy checkpoint.*{FORMAT}"):
        load_checkpoint(other)
    good = tiny_checkpoint()
    shrunk = replace(good, config=good.config.model_copy(update={"hidden": 16}))
    shrunk.save(tmp_path / "shrunk.pt")
    with pytest.raises(CheckpointError, match="do not fit the network's configuration"):
        load_checkpoint(tmp_path / "shrunk.pt")


def test_the_shipped_checkpoint_loads_and_says_how_it_was_made() -> None:
    policy = LearnedPolicy.load("learned")
    meta = policy.checkpoint.meta
    assert meta["command"].startswith("lilo train ") and len(meta["dataset_sha256"]) == 64
    assert meta["history"]["loss"][-1] < meta["history"]["loss"][0]
    assert SHIPPED.stat().st_size < 8 * 2**20
    policy.reset("pick up the black bowl")
    chunk = policy.act(_observation())
    assert 1 <= len(chunk) <= 8 and chunk.shape[1] == 7 and np.all(np.isfinite(chunk))


def test_policy_names() -> None:
    assert checkpoint_path("learned") == SHIPPED
    assert checkpoint_path("learned:/x/y.pt") == Path("/x/y.pt")
    for bad in ("learned:", "learnedx"):
        with pytest.raises(CheckpointError, match="expected `learned` or `learned:PATH`"):
            checkpoint_path(bad)


def test_make_policy_loads_a_learned_checkpoint_that_renders(saved: Path, tmp_path: Path) -> None:
    policy, needs_pixels = make_policy(f"learned:{saved}", seed=0)
    assert isinstance(policy, LearnedPolicy) and needs_pixels
    with pytest.raises(WorldUnavailable, match="no such checkpoint file"):
        make_policy(f"learned:{tmp_path / 'missing.pt'}", seed=0)


@pytest.mark.parametrize("command", ["run", "serve"])
def test_a_bad_checkpoint_is_exit_2_at_the_cli(
    command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"PK\x03\x04 truncated")
    args = (
        ["run", "tasks/table_org.lilo"]
        if command == "run"
        else ["serve", "--protocol", "openpi", "--port", "0"]
    )
    assert main([*args, "--policy", f"learned:{corrupt}"]) == 2
    err = capsys.readouterr().err
    assert "not a readable torch checkpoint" in err and str(corrupt) in err and "Traceback" not in err


@pytest.mark.parametrize("protocol", ["openpi", "openvla-oft"])
def test_served_over_both_wire_protocols_it_answers_its_own_chunks(saved: Path, protocol: str) -> None:
    wire = load_wire_checkpoint("lilo-embedded")
    local = LearnedPolicy(load_checkpoint(saved))
    served = LearnedPolicy(load_checkpoint(saved))
    client_type = OpenPIClient if protocol == "openpi" else OpenVLAOFTClient
    with (
        make_server(protocol, lambda: served, wire).start() as server,
        client_type(server.url, wire, SETTINGS) as client,
    ):
        for seed in range(2):
            client.reset("pick up the black bowl")
            local.reset("pick up the black bowl")
            obs = _observation(seed)
            np.testing.assert_allclose(client.act(obs), local.act(obs), atol=1e-6)
