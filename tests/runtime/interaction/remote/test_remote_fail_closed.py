"""``lilo run`` against policy servers that fail: every fault is a world fault (exit 4), within the
stated timeout, with one clear line on stderr, no traceback, and a trace file ending in its summary.

The servers are fault-injecting fakes on 127.0.0.1 (``remote_fakes``); the run is the real one, in
the simulator, through the stock LIBERO checkpoint descriptions.
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from remote_fakes import FakeOFTServer, FakeOpenPIServer, OFTExchange, send_actions, send_metadata
from websockets.sync.server import ServerConnection

from lilo_dsl.cli import main
from runtime.interaction.remote.codecs import json_dumps, msgpack_packb

pytestmark = pytest.mark.sim

PROGRAM = "scene soup_cheese\npick(alphabet_soup_1)\n"
TIMEOUT_S = 1.0
SLACK_S = 2.5
"""What a fault may take beyond the stated timeout: closing the socket, the run's end, the trace."""


class Arrivals:
    """When the fake received its first request (monotonic seconds)."""

    def __init__(self) -> None:
        self.first: float | None = None

    def mark(self) -> None:
        if self.first is None:
            self.first = time.monotonic()


def _run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], address: str, arrivals: Arrivals
) -> tuple[int, str, list[dict[str, Any]], float]:
    program = tmp_path / "one.lilo"
    program.write_text(PROGRAM, encoding="utf-8")
    trace = tmp_path / "trace.jsonl"
    capsys.readouterr()
    rc = main(["run", str(program), "--policy", address, "--trace", str(trace)])
    ended = time.monotonic()
    err = capsys.readouterr().err
    lines = [json.loads(line) for line in trace.read_text(encoding="utf-8").splitlines()]
    after_first = ended - arrivals.first if arrivals.first is not None else float("nan")
    return rc, err, lines, after_first


def _assert_world_fault(rc: int, err: str, lines: list[dict[str, Any]], message: str) -> None:
    assert rc == 4, err
    assert "Traceback" not in err, err
    errors = [line for line in err.splitlines() if line.startswith("lilo run:") and "retrying" not in line]
    assert len(errors) == 1, err
    assert message in errors[0], err
    assert lines and lines[-1]["kind"] == "summary" and lines[-1]["reason"] == "world", lines[-1:]
    assert message in lines[-1]["message"]


OFTFault = Callable[[OFTExchange, threading.Event], None]


def _never(exchange: OFTExchange, stop: threading.Event) -> None:
    stop.wait(30.0)


def _status_500(exchange: OFTExchange, stop: threading.Event) -> None:
    exchange.reply("Internal Server Error", 500)


def _close(exchange: OFTExchange, stop: threading.Event) -> None:
    exchange.drop()


def _oft_rows(rows: Any) -> OFTFault:
    return lambda exchange, stop: exchange.reply(json_dumps(rows))


def _raw(text: str) -> OFTFault:
    return lambda exchange, stop: exchange.reply(text)


OFT_FAULTS: dict[str, tuple[OFTFault, str, str]] = {
    "no answer in time": (_never, "", f"no reply within {TIMEOUT_S:g} s"),
    "HTTP 500": (_status_500, "", "answered HTTP 500"),
    "closes": (_close, "", "connection failed mid-request"),
    "0-d actions": (_oft_rows(np.array(0.5)), "", "must be an array, got float64"),
    "wrong rank": (_oft_rows(np.zeros((8, 7, 1))), "", "got (8, 7, 1)"),
    "NaN": (_oft_rows([np.full(7, np.nan)] * 8), "", "NaN or infinity"),
    "nested deeply": (_raw("[" * 100_000 + "]" * 100_000), "", "too deeply"),
    "nested beyond the bound": (_raw("[" * 40 + "]" * 40), "", "deeper than 16 levels"),
    "larger than the cap": (_raw(" " * (2 * 2**20)), "&max_reply_mb=1", "exceeds the cap of 1048576"),
}


@pytest.mark.parametrize("fault", list(OFT_FAULTS))
def test_openvla_oft_fault_is_a_world_fault(
    fault: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    behave, extra, message = OFT_FAULTS[fault]
    arrivals = Arrivals()

    def serve(index: int, exchange: OFTExchange, stop: threading.Event) -> None:
        arrivals.mark()
        behave(exchange, stop)

    with FakeOFTServer(serve) as fake:
        address = f"{fake.url}?checkpoint=openvla-oft-libero&timeout_s={TIMEOUT_S:g}{extra}"
        rc, err, lines, after_first = _run(tmp_path, capsys, address, arrivals)
    _assert_world_fault(rc, err, lines, message)
    assert after_first < TIMEOUT_S + SLACK_S, after_first
    assert fake.requests == 1  # nothing was retried after the request reached the server


OpenPIFault = Callable[[ServerConnection, threading.Event], None]


def _ws_never(ws: ServerConnection, stop: threading.Event) -> None:
    stop.wait(30.0)


def _ws_error(ws: ServerConnection, stop: threading.Event) -> None:
    ws.send("Traceback (most recent call last):\n  ...\nKeyError: 'observation/image'\n")
    ws.close(1011, "Internal server error. Traceback included in previous frame.")


def _ws_close(ws: ServerConnection, stop: threading.Event) -> None:
    ws.socket.close()


def _ws_actions(actions: Any) -> OpenPIFault:
    return lambda ws, stop: send_actions(ws, actions)


def _ws_raw(data: bytes) -> OpenPIFault:
    return lambda ws, stop: ws.send(data)


OPENPI_FAULTS: dict[str, tuple[OpenPIFault, str, str]] = {
    "no answer in time": (_ws_never, "", f"no reply within {TIMEOUT_S:g} s"),
    "error frame": (_ws_error, "", "KeyError: 'observation/image'"),
    "closes": (_ws_close, "", "connection dropped mid-request"),
    "0-d actions": (_ws_actions(np.array(0.5)), "", "got ()"),
    "wrong rank": (_ws_actions(np.zeros((10, 7, 1))), "", "got (10, 7, 1)"),
    "NaN": (_ws_actions(np.full((10, 7), np.nan)), "", "NaN or infinity"),
    "nested deeply": (_ws_raw(b"\x91" * 2000 + b"\x90"), "", "not valid msgpack"),
    "nested beyond the bound": (
        _ws_raw(msgpack_packb({"actions": np.zeros((10, 7)), "x": [[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]})),
        "",
        "deeper than 16 levels",
    ),
    "larger than the cap": (
        _ws_actions(np.zeros((40_000, 7))),
        "&max_reply_mb=1",
        "exceeds the cap of 1048576",
    ),
}


@pytest.mark.parametrize("fault", list(OPENPI_FAULTS))
def test_openpi_fault_is_a_world_fault(
    fault: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    behave, extra, message = OPENPI_FAULTS[fault]
    arrivals = Arrivals()

    def serve(index: int, ws: ServerConnection, stop: threading.Event) -> None:
        send_metadata(ws)
        ws.recv()
        arrivals.mark()
        behave(ws, stop)
        stop.wait(30.0)

    with FakeOpenPIServer(serve) as fake:
        address = f"{fake.url.replace('ws://', 'openpi://')}?checkpoint=openpi-pi05-libero&timeout_s={TIMEOUT_S:g}{extra}"
        rc, err, lines, after_first = _run(tmp_path, capsys, address, arrivals)
    _assert_world_fault(rc, err, lines, message)
    assert after_first < TIMEOUT_S + SLACK_S, after_first
    assert fake.connections == 1


def test_refused_connections_are_retried_a_bounded_number_of_times_and_said(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with FakeOpenPIServer(lambda *_: None, listen=False) as fake:
        address = f"{fake.url.replace('ws://', 'openpi://')}?checkpoint=openpi-pi05-libero&timeout_s=1"
        arrivals = Arrivals()
        arrivals.first = time.monotonic()
        rc, err, lines, _ = _run(tmp_path, capsys, address, arrivals)
    _assert_world_fault(rc, err, lines, "no connection after 5 attempts")
    retries = [line for line in err.splitlines() if "retrying" in line]
    assert len(retries) == 4 and all(line.startswith("lilo run: ") for line in retries), err
    assert "(attempt 4 of 5)" in retries[-1]


def test_bench_keeps_a_broken_episode_out_of_sr_and_reruns_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # It used to be a task failure (SR 0) that a resumed bench never ran again.
    program = tmp_path / "one.lilo"
    program.write_text(
        "scene soup_cheese\npick(alphabet_soup_1) [retries=0, timeout=0.5s]\n", encoding="utf-8"
    )
    healthy = threading.Event()

    def serve(index: int, exchange: OFTExchange, stop: threading.Event) -> None:
        if healthy.is_set():
            exchange.reply(json_dumps([np.zeros(7)] * 8))  # stands still: the step times out, a failure
        else:
            exchange.reply("Internal Server Error", 500)

    out = tmp_path / "bench"
    with FakeOFTServer(serve) as fake:
        args = ["bench", str(program), "--trials", "1", "--workers", "1", "--out", str(out)]
        args += ["--policy", f"{fake.url}?checkpoint=openvla-oft-libero&timeout_s=2"]
        assert main(args) == 0
        first = capsys.readouterr().out
        healthy.set()
        assert main(args) == 0
        second = capsys.readouterr().out
    records = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert len(records) == 2, records  # the broken episode ran again on resume
    assert "HTTP 500" in records[0]["error"] and records[0]["reason"] == "world"
    assert "error" not in records[1] and records[1]["reason"] == "exhausted"
    assert "broken (the world broke: policy server" in first and "1 broken, left out of SR" in first
    assert "0 broken" in second
