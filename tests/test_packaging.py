"""The wheel ships the grammar, skill libraries and tasks: `lilo check` works from an installed copy."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("dist")
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(out),
            str(ROOT),
        ],
        check=True,
        capture_output=True,
    )
    (built,) = out.glob("lilo-*.whl")
    return built


def test_wheel_carries_resources(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "lilo_dsl/_share/grammar/lilo.lark" in names
    assert "lilo_dsl/_share/skills/libero.yaml" in names
    assert "lilo_dsl/_share/tasks/table_org.lilo" in names
    assert any(n.startswith("lilo_dsl/_share/tasks/scenes/") for n in names)
    assert any(n.startswith("runtime/") for n in names)
    assert "runtime/interaction/noise_profiles/noisy-80.yaml" in names
    assert any(n.startswith("runtime/interaction/remote/checkpoint_specs/") for n in names)
    assert "runtime/learned/checkpoints/lilo-wrist-v1.pt" in names  # `--policy learned`


def test_installed_check_runs_from_another_directory(wheel: Path, tmp_path: Path) -> None:
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target), str(wheel)],
        check=True,
        capture_output=True,
    )
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    program = elsewhere / "soup.lilo"
    program.write_text(
        'task soup "Soup"\nscene soup_cheese\ngoal in(alphabet_soup_1, basket_1)\n\n'
        "pick(alphabet_soup)\n  -> place(alphabet_soup, basket)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(target)}
    code = (
        "import sys, lilo_dsl; assert lilo_dsl.__file__.startswith(sys.argv[1]), lilo_dsl.__file__;"
        "from lilo_dsl.cli import main; raise SystemExit(main(['check', 'soup.lilo']))"
    )
    done = subprocess.run(
        [sys.executable, "-c", code, str(target)], cwd=elsewhere, env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert "ok: soup.lilo: 2 steps" in done.stdout
