"""Remote skill policies from an address: what ``--policy openpi://HOST:PORT`` or ``http://…`` means.

``openpi://HOST:PORT[/PATH]`` (or ``ws://``, ``wss://``) reaches an openpi websocket server;
``http://HOST:PORT[/act]`` (or ``https://``) an OpenVLA-OFT server, whose path defaults to ``/act``.
Query parameters: ``checkpoint=NAME|FILE`` (default ``lilo-embedded``, what ``lilo serve`` speaks),
``double_encode=1`` (OpenVLA-OFT only), ``timeout_s=SECONDS`` (the limit of every call, the first
included), ``first_timeout_s=SECONDS`` (a longer limit for the very first call only, for servers that
compile on it; default: ``timeout_s``), ``max_reply_mb=MB`` (the reply size cap, default 16).
Without ``timeout_s`` a call may take 10 s and the first 60 s. When the environment variable
``LILO_POLICY_TOKEN`` is set, every request carries it as ``Authorization: Api-Key <token>`` (what
``lilo serve --token`` checks); a token is kept out of the address so that it stays out of logs.
"""

from __future__ import annotations

import os
from urllib.parse import parse_qs, urlsplit, urlunsplit

from runtime.interaction.remote.checkpoints import load_checkpoint
from runtime.interaction.remote.errors import RemoteConfigError
from runtime.interaction.remote.openpi import OpenPIClient
from runtime.interaction.remote.openvla_oft import OpenVLAOFTClient
from runtime.interaction.remote.transport import ClientSettings

DEFAULT_CHECKPOINT = "lilo-embedded"
_OPENPI_SCHEMES = {"openpi": "ws", "ws": "ws", "wss": "wss"}
_HTTP_SCHEMES = {"http", "https"}
TOKEN_ENV = "LILO_POLICY_TOKEN"
_KNOWN_PARAMS = {"checkpoint", "double_encode", "timeout_s", "first_timeout_s", "max_reply_mb"}


def remote_policy(spec: str) -> OpenPIClient | OpenVLAOFTClient:
    """The client (a :class:`SkillPolicy`) for a policy address; nothing is connected yet.

    Raises:
        RemoteConfigError: an unknown scheme, a missing host or port, an unknown query parameter or
            value, or a checkpoint that does not describe the address's protocol.
    """
    parts = urlsplit(spec)
    if parts.scheme not in _OPENPI_SCHEMES and parts.scheme not in _HTTP_SCHEMES:
        raise RemoteConfigError(f"policy address {spec!r}: scheme must be openpi, ws, wss, http or https")
    try:
        port = parts.port
    except ValueError as exc:
        raise RemoteConfigError(f"policy address {spec!r}: {exc}") from exc
    if not parts.hostname or port is None:
        raise RemoteConfigError(f"policy address {spec!r} needs a host and a port")
    params = {k: v[-1] for k, v in parse_qs(parts.query, keep_blank_values=True).items()}
    unknown = sorted(set(params) - _KNOWN_PARAMS)
    if unknown:
        raise RemoteConfigError(
            f"policy address {spec!r}: unknown parameters {unknown} (known: {sorted(_KNOWN_PARAMS)})"
        )
    checkpoint = load_checkpoint(params.get("checkpoint", DEFAULT_CHECKPOINT))
    settings = _settings(spec, params)
    token = os.environ.get(TOKEN_ENV) or None
    if parts.scheme in _OPENPI_SCHEMES:
        if "double_encode" in params:
            raise RemoteConfigError(
                f"policy address {spec!r}: double_encode applies to OpenVLA-OFT (http) only"
            )
        uri = urlunsplit((_OPENPI_SCHEMES[parts.scheme], parts.netloc, parts.path, "", ""))
        return OpenPIClient(uri, checkpoint, settings, api_key=token)
    double = params.get("double_encode", "0")
    if double not in ("0", "1"):
        raise RemoteConfigError(f"policy address {spec!r}: double_encode must be 0 or 1")
    url = urlunsplit((parts.scheme, parts.netloc, parts.path or "/act", "", ""))
    return OpenVLAOFTClient(url, checkpoint, settings, double_encode=double == "1", api_key=token)


def _positive(spec: str, params: dict[str, str], name: str) -> float | None:
    if name not in params:
        return None
    try:
        value = float(params[name])
    except ValueError:
        value = -1.0
    if not value > 0 or value == float("inf"):
        raise RemoteConfigError(f"policy address {spec!r}: {name} must be a positive number")
    return value


def _settings(spec: str, params: dict[str, str]) -> ClientSettings:
    """The client settings an address's query asks for; every timeout holds from the first call on."""
    timeout_s = _positive(spec, params, "timeout_s")
    first_s = _positive(spec, params, "first_timeout_s")
    max_mb = _positive(spec, params, "max_reply_mb")
    update: dict[str, object] = {}
    if timeout_s is not None:
        update["call_timeout_s"] = timeout_s
        update["first_call_timeout_s"] = first_s  # None: the first call gets timeout_s too
    elif first_s is not None:
        update["first_call_timeout_s"] = first_s
    if max_mb is not None:
        update["max_reply_bytes"] = max(1024, int(max_mb * 2**20))
    return ClientSettings.model_validate(update)
