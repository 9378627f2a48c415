"""``lilo report`` and ``lilo run --report``: the page shows every step with its outcome, the decisions on
the timeline, the failures and the frames; it is self-contained; a bad trace is a located error; the
page renders in headless Chromium with its steps on screen."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

from lilo_dsl import cli as lilo_cli

ROOT = Path(__file__).resolve().parents[3]
T19 = ROOT / "tasks" / "table_org.lilo"
CHROMIUM = Path("/usr/bin/chromium")


def lilo(*argv: str | Path) -> int:
    return lilo_cli.main([str(a) for a in argv])


@pytest.fixture(scope="module")
def t19_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A symbolic T19 run with a retry (step 3), two backtracks (step 6 twice) and one more (step 14)."""
    out = tmp_path_factory.mktemp("t19")
    trace, report = out / "run.jsonl", out / "run.html"
    code = lilo(
        "run", T19, "--world", "symbolic", "--fail", "3", "--fail", "6", "--fail", "6:2", "--fail", "14",
        "--trace", trace, "--report", report, "--json",
    )  # fmt: skip
    assert code == 0
    return trace, report


def test_run_report_shows_each_step_its_outcome_and_the_decisions(t19_run: tuple[Path, Path]) -> None:
    html = t19_run[1].read_text(encoding="utf-8")
    rows = re.findall(r"<tr id='step-(\d+)' class='step (\w+)'>", html)
    assert [int(n) for n, _ in rows] == list(range(1, 17))
    assert {state for _, state in rows} == {"success"}
    assert "✓ succeeded after 2 failures" in html  # step 6
    assert html.count('class="decision backtrack"') == 3 and html.count('class="decision retry"') == 1
    assert html.count("<tr class='failed-exec'>") == 4
    assert "injected failure of execution 2" in html
    assert "✓ done" in html and "id='result'>success<" in html


def test_the_report_is_self_contained(t19_run: tuple[Path, Path]) -> None:
    html = t19_run[1].read_text(encoding="utf-8")
    assert "<script" not in html and "<link" not in html
    assert not re.search(r"(src|href)=['\"](?!data:|#)", html)
    assert "url(" not in html.replace("url(#arrow)", "")


def test_lilo_report_of_the_trace_file_is_the_report_of_the_run(
    t19_run: tuple[Path, Path], tmp_path: Path
) -> None:
    trace, from_run = t19_run
    out = tmp_path / "again.html"
    assert lilo("report", trace, "-o", out) == 0
    assert out.read_text(encoding="utf-8") == from_run.read_text(encoding="utf-8")


def test_restart_fallback_skip_and_abort_are_drawn(tmp_path: Path) -> None:
    program = tmp_path / "p.lilo"
    program.write_text(
        "scene table_org\n"
        "{ pick(tomato_sauce_1) -> place(tomato_sauce_1, basket_1) [retries=0] } [retries=1]\n"
        "  -> { pick(black_bowl_1) -> place(black_bowl_1, plate_1) [retries=0] }"
        " | { pick(black_bowl_2) -> place(black_bowl_2, plate_1) }\n"
        "  -> open(bottom_drawer) [on_fail=skip] -> close(bottom_drawer) [retries=0]\n",
        encoding="utf-8",
    )
    trace, report = tmp_path / "t.jsonl", tmp_path / "r.html"
    fails = ["--fail", "2", "--fail", "4", "--fail", "7", "--fail", "8"]
    code = lilo("run", program, "--world", "symbolic", *fails, "--trace", trace, "--report", report, "--json")
    assert code == 3
    html = report.read_text(encoding="utf-8")
    decisions = [json.loads(line)["decision"] for line in trace.read_text(encoding="utf-8").splitlines()[:-1]]
    for decision in ("restart", "fallback", "skip"):
        assert decision in decisions
        assert f'class="decision {decision}"' in html
    assert decisions[-1] == "abort" and "✗ abort" in html
    assert "id='step-8' class='step failure'" in html and "id='result'>failure<" in html


def test_frames_of_a_recording_are_inlined(t19_run: tuple[Path, Path], tmp_path: Path) -> None:
    from PIL import Image

    gif = tmp_path / "rec.gif"
    frames = [Image.new("RGB", (64, 32), (12 * i, 90, 160)) for i in range(20)]
    frames[0].save(gif, save_all=True, append_images=frames[1:], duration=100, loop=0)
    out = tmp_path / "r.html"
    assert lilo("report", t19_run[0], "--frames", gif, "-o", out) == 0
    html = out.read_text(encoding="utf-8")
    assert html.count("src='data:image/jpeg;base64,") == 12
    assert "frame 20 of 20, 1.9 s into the recording" in html


@pytest.mark.parametrize(
    ("content", "where", "says"),
    [
        ('{"kind": "event", "step": 1\n', ":1:", "not JSON"),
        ("[1, 2]\n", ":1:", "not a JSON object"),
        ('{"kind": "event", "call": "pick(a)"}\n', ":1:", "has no `step`"),
        ('\n{"kind": "event", "step": 1, "call": "p", "execution": 1, "outcome": "won", "decision": "next",'
         ' "goto": 2}\n', ":2:", "unknown outcome `won`"),
        ('{"kind": "event", "step": "1", "call": "p", "execution": 1, "outcome": "success",'
         ' "decision": "next", "goto": 2}\n', ":1:", "`step` is \"1\", expected int"),
        ('{"kind": "summary", "result": "success", "reason": null, "steps": 1, "completed": 1}\n'
         '{"kind": "x"}\n', ":2:", "after the summary"),
        ('{"kind": "frame"}\n', ":1:", "not a trace record"),
        ("", ": ", "the trace is empty"),
    ],
)  # fmt: skip
def test_a_bad_trace_is_a_located_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str, where: str, says: str
) -> None:
    trace = tmp_path / "bad.jsonl"
    trace.write_text(content, encoding="utf-8")
    assert lilo("report", trace) == 2
    err = capsys.readouterr().err
    assert f"lilo report: {trace}{where}" in err and says in err and "Traceback" not in err
    assert not (tmp_path / "bad.html").exists()


def test_a_missing_or_binary_trace_and_an_unwritable_output_are_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], t19_run: tuple[Path, Path]
) -> None:
    assert lilo("report", tmp_path / "none.jsonl") == 2
    assert "cannot read it" in capsys.readouterr().err
    binary = tmp_path / "b.jsonl"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    assert lilo("report", binary) == 2
    assert "not UTF-8" in capsys.readouterr().err
    assert lilo("report", t19_run[0], "-o", tmp_path / "no" / "dir.html") == 2
    assert "cannot write" in capsys.readouterr().err
    assert lilo("report", t19_run[0], "--frames", tmp_path / "none.gif") == 2
    assert "no such file" in capsys.readouterr().err


def test_a_trace_cut_short_still_renders(t19_run: tuple[Path, Path], tmp_path: Path) -> None:
    lines = t19_run[0].read_text(encoding="utf-8").splitlines()
    cut = tmp_path / "cut.jsonl"
    cut.write_text("\n".join(lines[:7]) + "\n", encoding="utf-8")
    assert lilo("report", cut, "--program", T19) == 0
    html = cut.with_suffix(".html").read_text(encoding="utf-8")
    assert "incomplete" in html and "id='step-16' class='step unreached'" in html


def _chromium(*args: str) -> subprocess.CompletedProcess[str]:
    profile = tempfile.mkdtemp(prefix="lilo-chromium-")
    try:
        return subprocess.run(
            [
                str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                "--no-first-run", "--disable-background-networking", "--disable-component-update",
                "--disable-sync",
                "--hide-scrollbars", f"--user-data-dir={profile}", *args,
            ],
            capture_output=True,
            text=True,
            timeout=180,
        )  # fmt: skip
    finally:
        shutil.rmtree(profile, ignore_errors=True)


@pytest.mark.skipif(not CHROMIUM.exists(), reason="headless Chromium (/usr/bin/chromium) is not installed")
def test_the_report_renders_in_headless_chromium_with_its_steps(
    t19_run: tuple[Path, Path], tmp_path: Path
) -> None:
    from PIL import Image

    url = t19_run[1].resolve().as_uri()
    dom = _chromium("--dump-dom", url)
    assert dom.returncode == 0, dom.stderr[-2000:]
    rows = re.findall(r'<tr id="step-(\d+)" class="step success">', dom.stdout)
    assert [int(n) for n in rows] == list(range(1, 17))
    assert "<svg" in dom.stdout and 'class="decision backtrack"' in dom.stdout
    shot = tmp_path / "shot.png"
    done = _chromium(f"--screenshot={shot}", "--window-size=1200,1400", url)
    assert done.returncode == 0 and shot.is_file(), done.stderr[-2000:]
    rgb = np.asarray(Image.open(shot).convert("RGB"), dtype=np.int32)
    assert rgb.shape == (1400, 1200, 3)
    # The step table's rows: many dark (text) pixels below the header, and the green of ✓ succeeded.
    table = rgb[150:700]
    assert int((table.sum(axis=2) < 330).sum()) > 5000
    green = (table[:, :, 1] > 120) & (table[:, :, 0] < 90) & (table[:, :, 2] < 110)
    assert int(green.sum()) > 300


@pytest.mark.sim
def test_a_recorded_sim_run_reports_its_frames_and_time_split(tmp_path: Path) -> None:
    program = tmp_path / "one.lilo"
    program.write_text(
        "scene table_org\npick(tomato_sauce_1) -> place(tomato_sauce_1, basket_1)\n", encoding="utf-8"
    )
    gif, report = tmp_path / "rec.gif", tmp_path / "r.html"
    code = lilo("run", program, "--seed", "3", "--record", gif, "--report", report)
    assert code in (0, 3)  # whether the clean policy's pick and place succeed is not what is tested
    html = report.read_text(encoding="utf-8")
    assert html.count("src='data:image/jpeg;base64,") == 12
    assert "(third-person and wrist views, simulated time)" in html
    assert "time: reach planning" in html and "arm motion" in html
    assert "id='step-2' class='step" in html
