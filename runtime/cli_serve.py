"""``lilo serve``: offer an embedded or learned skill policy over the openpi or OpenVLA-OFT wire format.

Registered through the ``lilo.commands`` entry point; imports nothing heavy until the command runs.
The server binds to 127.0.0.1 unless told otherwise, prints one line ``serving <protocol> <checkpoint>
at <url>`` once it listens (with ``--port 0`` that is how a caller learns the port), and runs until
interrupted (SIGINT or SIGTERM), then exits 0. It bounds what clients can make it hold
(``--max-message-mb``, ``--read-timeout-s``, ``--idle-timeout-s``, ``--max-connections``) and, given a
token (``--token`` or the environment variable ``LILO_SERVE_TOKEN``), refuses every request that does
not carry ``Authorization: Api-Key <token>``.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import threading
from typing import Any

from runtime import argtypes

DEFAULT_PORTS = {"openpi": 8000, "openvla-oft": 8777}
"""The upstream servers' default ports."""

EXIT_USAGE = 2
TOKEN_ENV = "LILO_SERVE_TOKEN"


def register(sub: Any) -> None:
    """Add the ``serve`` subcommand to ``sub`` (an ``argparse`` subparsers action)."""
    p = sub.add_parser(
        "serve", help="serve an embedded or learned skill policy over a VLA server's wire format"
    )
    p.add_argument("--protocol", required=True, choices=sorted(DEFAULT_PORTS), help="wire format to speak")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default: loopback only)")
    p.add_argument(
        "--port", type=argtypes.port, help="port to bind, 0 for any free one (default: the protocol's usual)"
    )
    p.add_argument(
        "--policy",
        default="embedded",
        metavar="NAME",
        help="embedded, embedded:LEVEL (a noise level, as `lilo run`), learned[:CHECKPOINT] (the learned "
        "wrist-image policy; without a path the shipped checkpoint) or module:callable of a SkillPolicy",
    )
    p.add_argument("--seed", type=argtypes.seed, default=0, help="seed of the embedded policy's noise")
    p.add_argument(
        "--checkpoint",
        default="lilo-embedded",
        metavar="NAME|FILE",
        help="wire conventions to serve with (a shipped checkpoint name or a YAML file)",
    )
    p.add_argument(
        "--token",
        default=None,
        metavar="TOKEN",
        help=f"require `Authorization: Api-Key TOKEN` on every request (default: ${TOKEN_ENV}, else none)",
    )
    p.add_argument(
        "--max-message-mb", type=argtypes.megabytes, default=16, metavar="MB", help="largest request (16)"
    )
    p.add_argument(
        "--read-timeout-s",
        type=argtypes.positive_seconds,
        default=10.0,
        metavar="S",
        help="limit for a request body (or websocket handshake) to arrive whole (10)",
    )
    p.add_argument(
        "--idle-timeout-s",
        type=argtypes.positive_seconds,
        default=60.0,
        metavar="S",
        help="close a connection that sends no request for this long (60)",
    )
    p.add_argument(
        "--max-connections",
        type=argtypes.connections,
        default=16,
        metavar="N",
        help="connections served at once; more are refused (16)",
    )
    p.set_defaults(func=run_serve)


def _load_policy(name: str, seed: int) -> Any:
    from runtime.interaction.policy import SkillPolicy
    from runtime.interaction.remote.errors import RemoteConfigError

    if name == "embedded" or name.startswith("embedded:") or name == "learned" or name.startswith("learned:"):
        from runtime.embodied import make_policy
        from runtime.errors import WorldUnavailable

        try:
            return make_policy(name, seed)[0]
        except WorldUnavailable as exc:
            raise RemoteConfigError(str(exc)) from exc
    module_name, sep, attr = name.partition(":")
    if not sep or not module_name or not attr:
        raise RemoteConfigError(
            f"--policy {name!r}: neither embedded[:LEVEL], learned[:PATH] nor module:callable"
        )
    try:
        factory = getattr(importlib.import_module(module_name), attr)
    except (ImportError, AttributeError) as exc:
        raise RemoteConfigError(f"--policy {name!r}: cannot load it: {exc}") from exc
    try:
        policy = factory()
    except Exception as exc:
        raise RemoteConfigError(f"--policy {name!r}: {attr}() failed: {exc!r}") from exc
    if not isinstance(policy, SkillPolicy):
        raise RemoteConfigError(f"--policy {name!r}: {name}() is not a SkillPolicy (reset, act)")
    return policy


def run_serve(args: argparse.Namespace) -> int:
    """Serve until interrupted; the exit code is 0, or 2 when the address cannot be bound."""
    from runtime.interaction.remote.checkpoints import load_checkpoint
    from runtime.interaction.remote.servers import ServerLimits, make_server

    checkpoint = load_checkpoint(args.checkpoint)
    port = DEFAULT_PORTS[args.protocol] if args.port is None else args.port
    if args.host not in ("127.0.0.1", "localhost", "::1"):
        print(f"lilo serve: warning: binding {args.host}, reachable beyond this machine", file=sys.stderr)
    token = args.token if args.token is not None else os.environ.get(TOKEN_ENV)
    limits = ServerLimits(
        max_message_bytes=args.max_message_mb * 2**20,
        read_timeout_s=args.read_timeout_s,
        idle_timeout_s=args.idle_timeout_s,
        max_connections=args.max_connections,
        token=token or None,
    )
    if limits.token is None and args.host not in ("127.0.0.1", "localhost", "::1"):
        print("lilo serve: warning: no --token, so anyone who reaches the port drives it", file=sys.stderr)
    try:
        # One policy now (a bad --policy fails here, before anything listens); openpi builds one more
        # for each further connection, so that clients never share a skill's state.
        server = make_server(
            args.protocol, lambda: _load_policy(args.policy, args.seed), checkpoint, args.host, port, limits
        )
    except OSError as exc:
        print(f"lilo serve: cannot listen on {args.host}:{port}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
    stop = threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.set())
    server.start()
    print(f"serving {args.protocol} {checkpoint.name} at {server.url}", flush=True)
    try:
        while not stop.wait(0.5):
            pass
    finally:
        server.close()
    return 0
