"""Training-time random erasing (LiLo-VLA): black rectangles on background pixels only.

The number of rectangles and the fraction of the image they cover together are drawn uniformly; the
foreground (gripper, reference object, grasped object) is never erased, so a policy learns to ignore
whatever lies outside it — the same thing deployment masking then shows it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

ImageArray = npt.NDArray[np.uint8]
BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class ErasingConfig:
    """The random-erasing distribution.

    Attributes:
        count: inclusive range of the number of rectangles, drawn uniformly.
        area_ratio: range of the total rectangle area over the image area, drawn uniformly.
        aspect: range of a rectangle's width / height, drawn log-uniformly.
    """

    count: tuple[int, int] = (1, 6)
    area_ratio: tuple[float, float] = (0.05, 0.35)
    aspect: tuple[float, float] = (0.33, 3.0)

    def __post_init__(self) -> None:
        lo, hi = self.count
        if not 0 <= lo <= hi:
            raise ValueError(f"count range {self.count} must satisfy 0 <= lo <= hi")
        a_lo, a_hi = self.area_ratio
        if not 0.0 <= a_lo <= a_hi <= 1.0:
            raise ValueError(f"area_ratio range {self.area_ratio} must lie in [0, 1], lo <= hi")
        if not 0.0 < self.aspect[0] <= self.aspect[1]:
            raise ValueError(f"aspect range {self.aspect} must be positive, lo <= hi")


@dataclass(frozen=True)
class Rect:
    """A rectangle in pixels: rows ``y0:y1``, columns ``x0:x1``."""

    x0: int
    y0: int
    x1: int
    y1: int


def sample_rects(
    height: int, width: int, rng: np.random.Generator, config: ErasingConfig = ErasingConfig()
) -> list[Rect]:
    """Draw the rectangles of one erasing: a count, a total area ratio split at random among them.

    Args:
        height: image height in pixels.
        width: image width in pixels.
        rng: the random generator.
        config: the distribution.

    Returns:
        The rectangles, each inside the image; they may overlap one another.
    """
    count = int(rng.integers(config.count[0], config.count[1] + 1))
    if count == 0:
        return []
    total = rng.uniform(*config.area_ratio) * height * width
    shares = rng.dirichlet(np.ones(count))
    rects = []
    log_lo, log_hi = np.log(config.aspect[0]), np.log(config.aspect[1])
    for share in shares:
        area = share * total
        aspect = float(np.exp(rng.uniform(log_lo, log_hi)))
        w = int(np.clip(round(np.sqrt(area * aspect)), 1, width))
        h = int(np.clip(round(area / w), 1, height))
        x0 = int(rng.integers(0, width - w + 1))
        y0 = int(rng.integers(0, height - h + 1))
        rects.append(Rect(x0, y0, x0 + w, y0 + h))
    return rects


def random_erasing(
    rgb: ImageArray,
    foreground: BoolArray,
    rng: np.random.Generator,
    config: ErasingConfig = ErasingConfig(),
) -> ImageArray:
    """Black out random rectangles of an image, on its background pixels only.

    Args:
        rgb: (H, W, 3) uint8 image; it is not modified.
        foreground: (H, W) boolean mask of the pixels to keep (gripper, reference and held object).
        rng: the random generator.
        config: the count and area distribution.

    Returns:
        A new (H, W, 3) uint8 image.
    """
    if rgb.shape[:2] != foreground.shape:
        raise ValueError(f"image {rgb.shape[:2]} and foreground {foreground.shape} differ in size")
    height, width = foreground.shape
    erase = np.zeros((height, width), dtype=bool)
    for r in sample_rects(height, width, rng, config):
        erase[r.y0 : r.y1, r.x0 : r.x1] = True
    out = rgb.copy()
    out[erase & ~foreground] = 0
    return out
