"""Training the learned policy: the loss falls on a tiny dataset, runs are seeded, erasing spares the
foreground, and the object-frame targets convert back exactly."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from learned_demos import write_demos

from runtime.geometry import exp_so3
from runtime.interaction.augment import ErasingConfig
from runtime.learned.dataset import LeRobotDataset
from runtime.learned.samples import (
    Normalizer,
    action_chunks,
    build_samples,
    remaining_classes,
    shrink_mask,
    to_object_frame,
    to_world_frame,
)
from runtime.learned.train import TrainConfig, TrainError, make_batch, train
from runtime.learned.vocab import UNK, Vocabulary

SMALL = TrainConfig(steps=60, batch_size=16, log_every=10, val_fraction=0.0)


@pytest.fixture(scope="module")
def demos(tmp_path_factory: pytest.TempPathFactory) -> LeRobotDataset:
    torch.set_num_threads(1)
    return LeRobotDataset.open(write_demos(tmp_path_factory.mktemp("demos") / "ds", episodes=4))


def test_a_tiny_training_run_lowers_its_loss(demos: LeRobotDataset) -> None:
    _, history = train(demos, SMALL)
    assert len(history.loss) == 6 and history.step[-1] == 60
    assert np.mean(history.loss[-2:]) < 0.6 * history.loss[0], history.loss
    assert history.l1[-1] < history.l1[0] and history.done_ce[-1] < history.done_ce[0]


def test_the_same_seed_gives_the_same_weights(demos: LeRobotDataset) -> None:
    config = SMALL.model_copy(update={"steps": 5})
    a, _ = train(demos, config)
    b, _ = train(demos, config)
    c, _ = train(demos, config.model_copy(update={"seed": 1}))
    assert a.weights.keys() == b.weights.keys()
    assert all(torch.equal(a.weights[k], b.weights[k]) for k in a.weights)
    assert not all(torch.equal(a.weights[k], c.weights[k]) for k in a.weights)


def test_held_out_episodes_are_left_out_of_training(demos: LeRobotDataset) -> None:
    checkpoint, history = train(
        demos, SMALL.model_copy(update={"steps": 3, "val_fraction": 0.25, "log_every": 3})
    )
    split = checkpoint.meta["split"]
    assert len(split["val"]) == 1 and sorted(split["train"] + split["val"]) == [0, 1, 2, 3]
    assert history.val_l1[-1] is not None and np.isfinite(history.val_l1[-1])


def test_training_erasing_touches_no_foreground_pixel(demos: LeRobotDataset) -> None:
    episodes = [(i, demos.episode(i)) for i in range(demos.num_episodes)]
    samples = build_samples(episodes, side=64, chunk=8)
    # The shrunk foreground covers every full-size foreground pixel (its 2×2 block is kept).
    for _, ep in episodes:
        big = ep.foreground
        small = shrink_mask(big, 64)
        assert np.all(np.repeat(np.repeat(small, 2, axis=1), 2, axis=2)[big])
    vocab = Vocabulary.build(["pick up the black bowl"], ["pick"])
    tokens = samples.token_table(vocab)
    norm = Normalizer.fit(samples.state, samples.targets[:, 0])
    index = np.arange(len(samples))
    config = ErasingConfig(count=(3, 6), area_ratio=(0.3, 0.6))
    image, *_ = make_batch(samples, tokens, index, norm, np.random.default_rng(0), config)
    erased = (image.permute(0, 2, 3, 1).numpy() * 255.0).round().astype(np.uint8)
    fg = samples.foreground[index]
    assert np.array_equal(erased[fg], samples.images[index][fg])
    changed = np.any(erased != samples.images[index], axis=-1)
    assert changed.any() and not (changed & fg).any()


def test_object_frame_actions_convert_back_exactly() -> None:
    rng = np.random.default_rng(3)
    R = np.stack([exp_so3(rng.normal(size=3)) for _ in range(5)])
    action = rng.normal(size=(5, 7)).astype(np.float32)
    obj = to_object_frame(action, R)
    back = np.stack([to_world_frame(obj[i : i + 1], R[i])[0] for i in range(5)])
    np.testing.assert_allclose(back, action, atol=1e-6)
    assert np.all(obj[:, 6] == action[:, 6])


def test_chunks_pad_with_stillness_and_the_done_classes_count_down() -> None:
    actions = np.arange(3 * 7, dtype=np.float64).reshape(3, 7)
    chunks = action_chunks(actions, 4)
    np.testing.assert_array_equal(chunks[0, :3], actions)
    np.testing.assert_array_equal(chunks[2, 1:, :6], 0.0)
    assert np.all(chunks[2, 1:, 6] == actions[-1, 6])
    assert list(remaining_classes(10, 4)) == [3] * 7 + [2, 1, 0]


def test_unknown_words_encode_as_unknown() -> None:
    vocab = Vocabulary.build(["pick up the black bowl"], ["pick"])
    ids = vocab.encode("pick up the purple bowl", "pick")
    assert vocab.tokens[ids[4]] == UNK and vocab.tokens[ids[5]] == "bowl" and ids[6] == 0
    assert vocab.unknown("pick up the purple bowl", "pick") == ["purple"]


def test_an_empty_dataset_is_refused(tmp_path: Path) -> None:
    class Empty:
        num_episodes = 0

        def episode(self, index: int) -> None:
            raise AssertionError("read an episode of an empty dataset")

    with pytest.raises(TrainError, match="no episodes"):
        train(Empty(), SMALL)  # type: ignore[arg-type]


def test_an_image_size_the_encoder_cannot_read_is_refused(demos: LeRobotDataset) -> None:
    with pytest.raises(TrainError, match="cannot read the dataset's images at 48×48"):
        train(demos, SMALL.model_copy(update={"policy": SMALL.policy.model_copy(update={"image_hw": 48})}))
