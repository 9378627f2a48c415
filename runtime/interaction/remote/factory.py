"""Remote skill policies from an address: what ``--policy openpi://HOST:PORT`` or ``http://…`` means.

``openpi://HOST:PORT[/PATH]`` (or ``ws://``, ``wss://``) reaches an openpi websocket server;
``http://HOST:PORT[/act]`` (or ``https://``) an OpenVLA-OFT server, whose path defaults to ``/act``.
Query parameters: ``checkpoint=NAME|FILE`` (default ``lilo-embedded``, what ``lilo serve`` speaks),
``double_encode=1`` (OpenVLA-OFT only), ``timeout_s=SECONDS`` (per call).
"""

from __future__ import annotations

from urllib.parse import parse_qs, urlsplit, urlunsplit

from runtime.interaction.remote.checkpoints import load_checkpoint
from runtime.interaction.remote.errors import RemoteConfigError
from runtime.interaction.remote.openpi import OpenPIClient
from runtime.interaction.remote.openvla_oft import OpenVLAOFTClient
from runtime.interaction.remote.transport import ClientSettings

DEFAULT_CHECKPOINT = "lilo-embedded"
_OPENPI_SCHEMES = {"openpi": "ws", "ws": "ws", "wss": "wss"}
_HTTP_SCHEMES = {"http", "https"}
_KNOWN_PARAMS = {"checkpoint", "double_encode", "timeout_s"}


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
    settings = ClientSettings()
    if "timeout_s" in params:
        try:
            settings = ClientSettings(call_timeout_s=float(params["timeout_s"]))
        except ValueError as exc:
            raise RemoteConfigError(f"policy address {spec!r}: timeout_s must be a positive number") from exc
    if parts.scheme in _OPENPI_SCHEMES:
        if "double_encode" in params:
            raise RemoteConfigError(
                f"policy address {spec!r}: double_encode applies to OpenVLA-OFT (http) only"
            )
        uri = urlunsplit((_OPENPI_SCHEMES[parts.scheme], parts.netloc, parts.path, "", ""))
        return OpenPIClient(uri, checkpoint, settings)
    double = params.get("double_encode", "0")
    if double not in ("0", "1"):
        raise RemoteConfigError(f"policy address {spec!r}: double_encode must be 0 or 1")
    url = urlunsplit((parts.scheme, parts.netloc, parts.path or "/act", "", ""))
    return OpenVLAOFTClient(url, checkpoint, settings, double_encode=double == "1")
