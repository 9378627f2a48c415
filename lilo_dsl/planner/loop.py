"""The planner loop: ask an OpenAI-compatible chat endpoint for a program, read and repair its reply,
and while errors remain send the diagnostics back, for a bounded number of rounds.

The endpoint is ``POST {url}/v1/chat/completions`` (``url`` may already end in ``/chat/completions``),
the protocol of llama.cpp's server, vLLM and Ollama. Constraint (``constrain``):

- ``gbnf``: the request carries ``grammar``, the scene's GBNF (llama.cpp's field);
- ``json``: ``response_format`` of type ``json_schema`` with the scene's flat schema;
- ``none``: no constraint;
- ``auto`` (default): ``gbnf``; a server that refuses the request (HTTP 400 or 422) is asked again with
  ``json``, and then with ``none``. A server that silently ignores a field is not constrained; its reply
  is read and checked all the same.

Every round is in the trace: the constraint sent, the reply, how it was read, each change and warning
located in the reply, the diagnostics left, and the feedback sent back.
"""

from __future__ import annotations

import json
import urllib.error
import urllib.request
from dataclasses import dataclass, field
from typing import Any

from ..diagnostics import Diagnostic, render_text, to_json_obj
from ..errors import LiloError
from ..scene import Scene
from ..skills import SkillLibrary
from ..worlds import Worlds
from .read import ReplyResult, read_reply

MAX_REPLY_BYTES = 4 << 20
CONSTRAINTS = ("auto", "gbnf", "json", "none")


class ServerError(LiloError):
    """The chat endpoint could not be reached or did not answer in its protocol."""


@dataclass
class Round:
    """One request and what came of it."""

    round: int
    constraint: str
    reply: str
    result: ReplyResult
    feedback: str | None = None

    def to_json(self) -> dict[str, Any]:
        """The round as JSON: reply, reading, changes (with reply spans), warnings and diagnostics."""
        r = self.result
        return {
            "round": self.round,
            "constraint": self.constraint,
            "reply": self.reply,
            "how": r.how,
            "program": r.text,
            "ok": r.ok,
            "changes": [
                {
                    "fix": c.fix,
                    "code": c.code,
                    "message": c.message,
                    "safe": c.safe,
                    "why": c.why,
                    "reply_start": c.reply_start,
                    "reply_end": c.reply_end,
                }
                for c in r.changes
            ],
            "left_out": [to_json_obj(d) for d in r.left_out],
            "diagnostics": [to_json_obj(d) for d in r.diagnostics],
            "feedback": self.feedback,
        }


@dataclass
class Trace:
    """Every round of one planning run; ``ok`` when the last round's program checks clean."""

    task: str
    rounds: list[Round] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """Whether the last program checks clean."""
        return bool(self.rounds) and self.rounds[-1].result.ok

    @property
    def program(self) -> str:
        """The last program read."""
        return self.rounds[-1].result.text if self.rounds else ""


class ChatClient:
    """A minimal client of an OpenAI-compatible chat completions endpoint (no retries, bounded reads)."""

    def __init__(self, url: str, model: str = "lilo-planner", timeout_s: float = 120.0) -> None:
        base = url.rstrip("/")
        if base.endswith("/chat/completions"):
            self.url = base
        elif base.endswith("/v1"):
            self.url = base + "/chat/completions"
        else:
            self.url = base + "/v1/chat/completions"
        self.model = model
        self.timeout_s = timeout_s

    def complete(self, messages: list[dict[str, str]], extra: dict[str, Any]) -> str:
        """The assistant's text for ``messages``; raises :class:`Refused` on a 400/422 and
        :class:`ServerError` on anything else that is not a completion."""
        body = json.dumps({"model": self.model, "messages": messages, "temperature": 0, **extra}).encode()
        request = urllib.request.Request(
            self.url, data=body, headers={"Content-Type": "application/json"}, method="POST"
        )
        try:
            with urllib.request.urlopen(request, timeout=self.timeout_s) as response:
                raw = response.read(MAX_REPLY_BYTES + 1)
        except urllib.error.HTTPError as e:
            if e.code in (400, 422):
                raise Refused(f"{self.url} refused the request (HTTP {e.code})") from None
            raise ServerError(f"{self.url} answered HTTP {e.code}") from None
        except (urllib.error.URLError, OSError, TimeoutError) as e:
            raise ServerError(f"cannot reach {self.url}: {getattr(e, 'reason', e)}") from None
        if len(raw) > MAX_REPLY_BYTES:
            raise ServerError(f"{self.url} sent more than {MAX_REPLY_BYTES} bytes")
        try:
            data = json.loads(raw)
            content = data["choices"][0]["message"]["content"]
        except (ValueError, KeyError, IndexError, TypeError):
            raise ServerError(f"{self.url} did not answer with a chat completion") from None
        if not isinstance(content, str):
            raise ServerError(f"{self.url} sent a completion without text content")
        return content


class Refused(ServerError):
    """The server refused the request's parameters (HTTP 400 or 422)."""


def constraint_body(kind: str, library: SkillLibrary, scene: Scene) -> dict[str, Any]:
    """The request fields that hold a decoder to the scene: GBNF, a JSON schema, or nothing."""
    if kind == "gbnf":
        from .emit import to_gbnf
        from .specialise import specialise

        return {"grammar": to_gbnf(specialise(library, scene))}
    if kind == "json":
        from .flat import planner_schema
        from .schema import specialise_schema

        schema = specialise_schema(planner_schema(), library, scene)
        return {
            "response_format": {
                "type": "json_schema",
                "json_schema": {"name": "lilo_program", "schema": schema, "strict": True},
            }
        }
    return {}


def feedback(result: ReplyResult) -> str:
    """What to tell the model about a program that does not check clean."""
    lines = [
        "Your program does not check clean. The program as read:",
        "```lilo",
        result.text.rstrip(),
        "```",
    ]
    diags = [d for d in result.diagnostics if d.is_error]
    if diags:
        lines += ["Problems:", render_text(diags, {d.file: result.text for d in diags}).rstrip()]
    if result.left_out:
        lines.append(
            "Not part of the program (separated by prose): " + "; ".join(d.message for d in result.left_out)
        )
    lines.append("Write the whole corrected program in one ```lilo block.")
    return "\n".join(lines)


def plan(
    task: str,
    scene: Scene,
    library: SkillLibrary,
    client: ChatClient,
    *,
    rounds: int = 3,
    constrain: str = "auto",
    shots: int = 2,
    worlds: Worlds | None = None,
) -> Trace:
    """Ask ``client`` for a program for ``task`` until it checks clean or ``rounds`` requests are spent.

    Raises:
        ServerError: the endpoint broke (unreachable, not the protocol, refused every constraint).
    """
    from .prompt import build_prompt

    if constrain not in CONSTRAINTS:
        raise LiloError(f"unknown constraint `{constrain}` (one of {', '.join(CONSTRAINTS)})")
    worlds = worlds or Worlds()
    messages = [{"role": "user", "content": build_prompt(task, scene, library, shots=shots, worlds=worlds)}]
    order = ["gbnf", "json", "none"] if constrain == "auto" else [constrain]
    trace = Trace(task)
    for n in range(1, max(1, rounds) + 1):
        reply, used = _ask(client, messages, order, library, scene)
        order = [used]
        result = read_reply(reply, scene=scene, library=library, worlds=worlds)
        r = Round(n, used, reply, result)
        trace.rounds.append(r)
        if result.ok:
            break
        if n < rounds:
            r.feedback = feedback(result)
            messages += [{"role": "assistant", "content": reply}, {"role": "user", "content": r.feedback}]
    return trace


def _ask(
    client: ChatClient, messages: list[dict[str, str]], order: list[str], library: SkillLibrary, scene: Scene
) -> tuple[str, str]:
    for i, kind in enumerate(order):
        try:
            return client.complete(messages, constraint_body(kind, library, scene)), kind
        except Refused:
            if i == len(order) - 1:
                raise
    raise ServerError("no constraint to try")  # pragma: no cover - order is never empty


def left_out_text(diags: list[Diagnostic]) -> str:
    """One line per left-out call (for the text trace)."""
    return "\n".join(f"  left out: {d.message} (reply {d.line}:{d.column})" for d in diags)
