"""`import lilo_dsl`, `lilo check` and `lilo fmt` load neither torch nor pybullet nor the runtime.

Each runs in a fresh interpreter, which then prints the heavy modules it has loaded."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ("torch", "pybullet", "runtime", "cv2", "pytorch_kinematics", "ompl", "toppra")
DRIVER = """
import contextlib, io, json, sys
{setup}
heavy = sorted(m for m in sys.modules if m.split(".")[0] in {heavy!r})
print(json.dumps({{"code": code, "heavy": heavy}}))
"""


def _run(setup: str) -> dict[str, object]:
    code = DRIVER.format(setup=setup, heavy=HEAVY)
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.splitlines()[-1])  # type: ignore[no-any-return]


def test_import_lilo_dsl_is_light() -> None:
    assert _run(
        "import lilo_dsl, lilo_dsl.check, lilo_dsl.fmt, lilo_dsl.export, lilo_dsl.generate\ncode = 0"
    ) == {
        "code": 0,
        "heavy": [],
    }


@pytest.mark.parametrize(
    "argv",
    [
        ["check", "tasks/table_org.lilo"],
        ["check", "--json", "tasks/real/tape_cup.lilo"],
        ["fmt", "tasks/table_org.lilo"],
    ],
    ids=["check", "check-json", "fmt"],
)
def test_cli_is_light(argv: list[str]) -> None:
    setup = (
        "from lilo_dsl.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        f"    code = main({argv!r})"
    )
    assert _run(setup) == {"code": 0, "heavy": []}
