"""The Reaching Module's names load on first use: a light submodule does not pull in torch."""

from __future__ import annotations

import subprocess
import sys

import runtime.reaching as reaching


def test_every_exported_name_has_a_home_and_loads() -> None:
    assert sorted(reaching.__all__) == sorted(reaching._HOME)
    for name in reaching.__all__:
        assert getattr(reaching, name).__name__ == name


def test_a_light_submodule_does_not_import_torch() -> None:
    code = "import sys, runtime.reaching.approach; print('torch' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "False"
