"""Pictures of the scenes from the third-person camera: ``python -m runtime.sim.snapshots OUT_DIR``."""

from __future__ import annotations

import argparse
from pathlib import Path

import imageio.v2 as imageio

from .camera import CameraConfig
from .world import SimWorld

SCENES_DIR = Path(__file__).resolve().parents[2] / "tasks" / "scenes"


def write_snapshots(out_dir: Path, size_px: int = 384, seed: int = 0) -> list[Path]:
    """Render every ``tasks/scenes/*.yaml`` at ``seed`` from ``agentview`` into ``out_dir/<scene>.png``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for manifest in sorted(SCENES_DIR.glob("*.yaml")):
        with SimWorld.from_manifest(manifest, seed=seed, camera=CameraConfig(size_px, size_px)) as world:
            path = out_dir / f"{manifest.stem}.png"
            imageio.imwrite(path, world.render("agentview").rgb)
            written.append(path)
    return written


def main() -> int:
    """Command line: write the pictures."""
    ap = argparse.ArgumentParser(description="Render every scene from the third-person camera.")
    ap.add_argument("out_dir", type=Path)
    ap.add_argument("--size", type=int, default=384, help="square image size in pixels")
    ap.add_argument("--seed", type=int, default=0, help="layout seed")
    args = ap.parse_args()
    for path in write_snapshots(args.out_dir, args.size, args.seed):
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
