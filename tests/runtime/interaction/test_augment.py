"""Random erasing: black rectangles on background pixels only, count and area drawn uniformly."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from runtime.interaction.augment import ErasingConfig, random_erasing, sample_rects


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), h=st.integers(8, 96), w=st.integers(8, 96))
def test_foreground_is_never_erased(seed: int, h: int, w: int) -> None:
    rng = np.random.default_rng(seed)
    rgb = rng.integers(1, 256, (h, w, 3), dtype=np.uint8)
    foreground = rng.random((h, w)) < 0.3
    out = random_erasing(rgb, foreground, np.random.default_rng(seed))
    assert np.array_equal(out[foreground], rgb[foreground])
    changed = np.any(out != rgb, axis=-1)
    assert np.all(out[changed] == 0)


def test_rectangles_respect_count_and_area() -> None:
    config = ErasingConfig(count=(2, 4), area_ratio=(0.1, 0.2))
    rng = np.random.default_rng(3)
    counts = []
    for _ in range(300):
        rects = sample_rects(64, 80, rng, config)
        counts.append(len(rects))
        area = sum((r.x1 - r.x0) * (r.y1 - r.y0) for r in rects) / (64 * 80)
        assert 0.1 * 0.8 <= area <= 0.2 * 1.2  # rounding to whole pixels
        for r in rects:
            assert 0 <= r.x0 < r.x1 <= 80 and 0 <= r.y0 < r.y1 <= 64
    assert set(counts) == {2, 3, 4}
    assert max(np.bincount(counts)[2:]) < 0.45 * len(counts)  # roughly uniform


def test_erasing_blackens_background_and_is_reproducible() -> None:
    rgb = np.full((50, 50, 3), 255, dtype=np.uint8)
    foreground = np.zeros((50, 50), dtype=bool)
    config = ErasingConfig(count=(3, 3), area_ratio=(0.3, 0.3))
    a = random_erasing(rgb, foreground, np.random.default_rng(7), config)
    b = random_erasing(rgb, foreground, np.random.default_rng(7), config)
    assert np.array_equal(a, b)
    black = np.all(a == 0, axis=-1).mean()
    assert 0.05 < black <= 0.31


def test_zero_rectangles_leave_the_image_alone() -> None:
    rgb = np.full((10, 10, 3), 9, dtype=np.uint8)
    out = random_erasing(rgb, np.zeros((10, 10), bool), np.random.default_rng(0), ErasingConfig(count=(0, 0)))
    assert np.array_equal(out, rgb)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"count": (3, 2)}, "count"),
        ({"area_ratio": (0.2, 1.5)}, "area_ratio"),
        ({"aspect": (0.0, 1.0)}, "aspect"),
    ],
)
def test_bad_configs_are_refused(kwargs: dict[str, tuple[float, float]], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        ErasingConfig(**kwargs)  # type: ignore[arg-type]
