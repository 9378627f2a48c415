"""Golden tests of `lilo check`: for each broken program under golden/, the exact text and JSON output.

Each ``golden/<case>.lilo`` has ``<case>.txt`` (exit code, stdout, stderr of ``lilo check <case>.lilo``)
and ``<case>.json`` (stdout of ``lilo check --json <case>.lilo``), run from the golden directory so
paths stay relative. Regenerate after an intended change with ``LILO_REGEN_GOLDEN=1 pytest <this file>``
and review the diff.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from lilo_dsl.cli import main
from lilo_dsl.diagnostics import CODES
from lilo_dsl.resources import resource_dir

GOLDEN = Path(__file__).parent / "golden"
CASES = sorted(p.stem for p in GOLDEN.glob("*.lilo"))
REGEN = os.environ.get("LILO_REGEN_GOLDEN") == "1"


def _run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(args)
    out, err = capsys.readouterr()
    # The shipped scenes' directory is absolute and differs between checkouts and installs.
    shipped = str(resource_dir("tasks"))
    return code, out.replace(shipped, "<shipped tasks>"), err.replace(shipped, "<shipped tasks>")


def _compare(path: Path, actual: str) -> None:
    if REGEN:
        path.write_text(actual, encoding="utf-8")
    assert path.exists(), f"{path.name} is missing: run with LILO_REGEN_GOLDEN=1 and review it"
    assert actual == path.read_text(encoding="utf-8")


@pytest.mark.parametrize("case", CASES)
def test_text_output(case: str, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(GOLDEN)
    code, out, err = _run(["check", f"{case}.lilo"], capsys)
    _compare(
        GOLDEN / f"{case}.txt", f"$ lilo check {case}.lilo\nexit {code}\n--- stdout\n{out}--- stderr\n{err}"
    )


@pytest.mark.parametrize("case", CASES)
def test_json_output(case: str, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(GOLDEN)
    code, out, err = _run(["check", "--json", f"{case}.lilo"], capsys)
    assert err == ""
    payload = json.loads(out)
    assert payload["ok"] is (code == 0)
    _compare(GOLDEN / f"{case}.json", out)


@pytest.mark.parametrize("case", CASES)
def test_case_shows_its_code(case: str) -> None:
    """A case named after a code produces that code; an ``ok_`` case produces nothing."""
    payload = json.loads((GOLDEN / f"{case}.json").read_text(encoding="utf-8"))
    codes = {d["code"] for d in payload["diagnostics"]}
    prefix = case.split("_")[0].upper()
    assert prefix in codes if prefix in CODES else (case.startswith("ok_") and not codes)


def test_every_code_has_a_golden_case() -> None:
    covered = {case.split("_")[0].upper() for case in CASES}
    assert set(CODES) <= covered


def test_missing_file_is_usage_error(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.chdir(tmp_path)
    code, out, _ = _run(["check", "--json", "absent.lilo"], capsys)
    assert code == 2
    (diag,) = json.loads(out)["diagnostics"]
    assert (diag["code"], diag["file"], diag["line"], diag["column"]) == ("E001", "absent.lilo", 1, 1)
    assert "cannot read `absent.lilo`" in diag["message"]
