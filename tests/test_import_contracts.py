"""The import contracts of pyproject.toml (``lint-imports``): kept by the code, and broken by an upward
import, a circle or a pybullet import outside runtime/sim."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LINT_IMPORTS = Path(sys.executable).with_name("lint-imports")


def _lint(tree: Path) -> subprocess.CompletedProcess[str]:
    if not LINT_IMPORTS.exists():
        pytest.fail(f"{LINT_IMPORTS} is missing: install the test extra (pip install -e '.[test]')")
    return subprocess.run(
        [str(LINT_IMPORTS), "--no-cache"],
        cwd=tree,
        env={"PYTHONPATH": str(tree), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """A copy of the two packages and the contracts, to break on purpose."""
    for package in ("lilo_dsl", "runtime"):
        shutil.copytree(ROOT / package, tmp_path / package, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    return tmp_path


def test_the_code_keeps_every_contract() -> None:
    result = _lint(ROOT)
    assert result.returncode == 0, result.stdout + result.stderr


BREAKS = {
    "runtime/sim/predicates.py": ("from runtime.embodied import Timings", "runtime: the commands, the bench"),
    "runtime/interaction/masking.py": ("import pybullet", "Only runtime.sim imports pybullet"),
    "lilo_dsl/check.py": ("import runtime.worlds", "never imports runtime"),
    "lilo_dsl/parser.py": ("import lilo_dsl.planner.repair", "below the planner"),
    "lilo_dsl/lalr.py": ("import lilo_dsl.parser", "No import circle"),
}
"""Per module, an import against the layers and the contract it breaks."""


def test_forbidden_imports_break_their_contracts(tree: Path) -> None:
    for module, (line, _) in BREAKS.items():
        path = tree / module
        path.write_text(path.read_text(encoding="utf-8") + f"\n{line}  # deliberately against the layers\n")
    result = _lint(tree)
    assert result.returncode != 0
    broken = " ".join(result.stdout.split("Broken contracts")[-1].split())
    for module, (_, contract) in BREAKS.items():
        assert contract in broken, (module, result.stdout)
