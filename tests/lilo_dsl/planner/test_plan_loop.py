"""`lilo plan` against a local server on 127.0.0.1 that speaks the OpenAI chat-completions protocol and
answers with scripted replies (no model runs here): constraint fields, repair, feedback rounds, the trace,
refusals and broken servers."""

from __future__ import annotations

import json
import threading
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

import pytest

from lilo_dsl.cli import main
from lilo_dsl.planner.loop import ChatClient, ServerError, plan
from lilo_dsl.scene import load_scene
from lilo_dsl.skills import load_library

ROOT = Path(__file__).resolve().parents[3]
SCENE = ROOT / "tasks" / "scenes" / "stove_moka.yaml"


class Scripted:
    """A chat server: each request gets the next scripted reply; ``refuse`` lists request fields that
    make it answer HTTP 400 (as a server that does not know them)."""

    def __init__(self, replies: list[str], refuse: tuple[str, ...] = (), broken: bool = False) -> None:
        self.replies = list(replies)
        self.refuse = refuse
        self.broken = broken
        self.requests: list[dict[str, Any]] = []
        owner = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self) -> None:
                length = int(self.headers.get("Content-Length", "0"))
                body = json.loads(self.rfile.read(length))
                owner.requests.append({"path": self.path, **body})
                if any(k in body for k in owner.refuse):
                    self.send_response(400)
                    self.end_headers()
                    return
                if owner.broken:
                    payload = b"<html>not a completion</html>"
                else:
                    text = owner.replies.pop(0)
                    payload = json.dumps(
                        {"choices": [{"message": {"role": "assistant", "content": text}}]}
                    ).encode()
                self.send_response(200)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(payload)))
                self.end_headers()
                self.wfile.write(payload)

            def log_message(self, *args: object) -> None:
                pass

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.server.server_address[1]}"

    def __enter__(self) -> Scripted:
        threading.Thread(target=self.server.serve_forever, daemon=True).start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.server.shutdown()
        self.server.server_close()


@pytest.fixture
def world() -> Iterator[tuple[Any, Any]]:
    yield load_scene(SCENE), load_library(ROOT / "skills" / "libero.yaml")


def test_a_clean_reply_ends_the_loop_in_one_round(world: tuple[Any, Any]) -> None:
    scene, library = world
    reply = "```lilo\nturn_on(stove_1) -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)\n```"
    with Scripted([reply]) as server:
        trace = plan("heat the coffee", scene, library, ChatClient(server.url))
    assert trace.ok and len(trace.rounds) == 1
    (request,) = server.requests
    assert request["path"] == "/v1/chat/completions"
    assert "root ::=" in request["grammar"]  # auto: the scene's GBNF, llama.cpp's field
    assert "moka_pot_1" in request["messages"][0]["content"]


def test_errors_go_back_and_every_round_is_in_the_trace(world: tuple[Any, Any]) -> None:
    scene, library = world
    replies = [
        "1. grab(moka_pot_1)\n2. put(moka_pot_1, kettle)",  # repairable names, an unknown object
        "pick(moka_pot_1) => place(moka_pot_1, stove_1) => turn_on(stove_1)",
    ]
    with Scripted(replies) as server:
        trace = plan("heat the coffee", scene, library, ChatClient(server.url), rounds=3)
    assert trace.ok and len(trace.rounds) == 2
    first = trace.rounds[0]
    assert not first.result.ok and first.feedback is not None and "kettle" in first.feedback
    assert {c.fix for c in first.result.changes} >= {"separator", "skill-alias"}
    second_request = server.requests[1]["messages"]
    assert [m["role"] for m in second_request] == ["user", "assistant", "user"]
    assert second_request[2]["content"] == first.feedback
    as_json = [r.to_json() for r in trace.rounds]
    assert as_json[1]["ok"] and any(c["fix"] == "separator" for c in as_json[1]["changes"])
    for c in as_json[0]["changes"]:
        assert c["reply_start"] is not None


def test_rounds_are_bounded(world: tuple[Any, Any]) -> None:
    scene, library = world
    with Scripted(["pick(kettle)"] * 5) as server:
        trace = plan("heat the coffee", scene, library, ChatClient(server.url), rounds=2)
    assert not trace.ok and len(trace.rounds) == 2 and len(server.requests) == 2
    assert trace.rounds[-1].feedback is None


def test_a_server_that_refuses_the_grammar_gets_the_json_schema(world: tuple[Any, Any]) -> None:
    scene, library = world
    reply = json.dumps({"steps": ["turn_on(stove_1)"]})
    with Scripted([reply], refuse=("grammar",)) as server:
        trace = plan("turn the stove on", scene, library, ChatClient(server.url))
    assert trace.ok and trace.rounds[0].constraint == "json"
    schema = server.requests[1]["response_format"]["json_schema"]["schema"]
    assert "anyOf" in json.dumps(schema)


def test_cli_plan_prints_the_program_and_the_trace(capsys: pytest.CaptureFixture[str]) -> None:
    reply = "Step 1: turn_on(stove_1)\nStep 2: pick(moka_pot_1)\nStep 3: place(moka_pot_1, stove_1)"
    with Scripted([reply]) as server:
        code = main(["plan", "--task", "heat it", "--scene", str(SCENE), "--llm", server.url, "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["ok"] and out["rounds"][0]["constraint"] == "gbnf"
    assert out["program"].startswith("turn_on(stove_1)")
    with Scripted([reply], refuse=("grammar", "response_format")) as server:
        assert (
            main(["plan", "--task", "t", "--scene", str(SCENE), "--llm", server.url, "--constrain", "json"])
            == 4
        )


def test_a_broken_or_absent_server_is_exit_4(tmp_path: Path) -> None:
    with Scripted([], broken=True) as server:
        assert main(["plan", "--task", "t", "--scene", str(SCENE), "--llm", server.url]) == 4
        with pytest.raises(ServerError):
            ChatClient(server.url).complete([{"role": "user", "content": "x"}], {})
    with Scripted([]) as server:
        url = server.url
    assert main(["plan", "--task", "t", "--scene", str(SCENE), "--llm", url, "--timeout", "2"]) == 4
    assert main(["plan", "--task", "t", "--scene", str(tmp_path / "none.yaml"), "--llm", url]) == 2
