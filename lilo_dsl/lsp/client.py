"""A small synchronous LSP client over a server process's stdio, for tests and benchmarks: it speaks the
base protocol (``Content-Length`` framed JSON-RPC) to a real ``lilo lsp`` as an editor would."""

from __future__ import annotations

import json
import queue
import subprocess
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import IO, Any

from pygls.uris import from_fs_path

Message = dict[str, Any]


class ServerError(Exception):
    """The server answered a request with an error, or stopped."""


class StdioClient:
    """Starts ``command``, then sends requests and notifications and collects what comes back."""

    def __init__(self, command: Sequence[str], cwd: Path | None = None) -> None:
        self.proc = subprocess.Popen(
            list(command), cwd=cwd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE
        )
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self._in: IO[bytes] = self.proc.stdin
        self._messages: queue.Queue[Message | None] = queue.Queue()
        self.notifications: list[Message] = []
        self._next_id = 0
        self._reader = threading.Thread(target=self._read, args=(self.proc.stdout,), daemon=True)
        self._reader.start()

    def _read(self, stream: IO[bytes]) -> None:
        while True:
            length = None
            while True:
                line = stream.readline()
                if not line:
                    self._messages.put(None)
                    return
                line = line.strip()
                if not line:
                    break
                name, _, value = line.decode("ascii").partition(":")
                if name.lower() == "content-length":
                    length = int(value)
            if length is None:
                continue
            self._messages.put(json.loads(stream.read(length)))

    def _send(self, message: Message) -> None:
        body = json.dumps(message).encode("utf-8")
        self._in.write(f"Content-Length: {len(body)}\r\n\r\n".encode("ascii") + body)
        self._in.flush()

    def notify(self, method: str, params: Any) -> None:
        """Send a notification."""
        self._send({"jsonrpc": "2.0", "method": method, "params": params})

    def request(self, method: str, params: Any, timeout_s: float = 30.0) -> Any:
        """Send a request and wait for its result (notifications that arrive meanwhile are kept)."""
        self._next_id += 1
        rid = self._next_id
        self._send({"jsonrpc": "2.0", "id": rid, "method": method, "params": params})
        reply = self._wait(lambda m: m.get("id") == rid and "method" not in m, timeout_s)
        if "error" in reply:
            raise ServerError(f"{method}: {reply['error']}")
        return reply.get("result")

    def wait_notification(
        self, method: str, match: Callable[[Any], bool] = lambda _: True, timeout_s: float = 30.0
    ) -> Any:
        """The params of the first kept or arriving notification ``method`` whose params ``match``;
        it is taken off the kept list."""
        for i, note in enumerate(self.notifications):
            if note["method"] == method and match(note.get("params")):
                del self.notifications[i]
                return note.get("params")
        msg = self._wait(
            lambda m: m.get("method") == method and "id" not in m and match(m.get("params")), timeout_s
        )
        return msg.get("params")

    def _wait(self, wanted: Callable[[Message], bool], timeout_s: float) -> Message:
        deadline = time.monotonic() + timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise ServerError(f"no answer within {timeout_s} s")
            try:
                msg = self._messages.get(timeout=left)
            except queue.Empty:
                continue
            if msg is None:
                err = self.proc.stderr.read().decode("utf-8", "replace") if self.proc.stderr else ""
                raise ServerError(f"the server stopped: {err[-2000:]}")
            if wanted(msg):
                return msg
            if "method" in msg and "id" not in msg:
                self.notifications.append(msg)
            elif "method" in msg:  # a request from the server (e.g. registerCapability): accept it
                self._send({"jsonrpc": "2.0", "id": msg["id"], "result": None})

    def initialize(self, root: Path) -> Any:
        """``initialize`` then ``initialized``; returns the server's capabilities."""
        result = self.request(
            "initialize",
            {"processId": None, "rootUri": uri_of(root), "capabilities": {}, "workspaceFolders": None},
        )
        self.notify("initialized", {})
        return result["capabilities"]

    def close(self) -> int:
        """``shutdown`` and ``exit``; returns the server's exit code."""
        try:
            self.request("shutdown", None, timeout_s=10.0)
            self.notify("exit", None)
            return self.proc.wait(timeout=10.0)
        except (ServerError, OSError, subprocess.TimeoutExpired):
            self.proc.kill()
            return self.proc.wait()
        finally:
            for stream in (self.proc.stdin, self.proc.stdout, self.proc.stderr):
                if stream is not None:
                    stream.close()


def uri_of(path: Path) -> str:
    """The ``file:`` URI of ``path``."""
    return from_fs_path(str(path.resolve())) or path.resolve().as_uri()
