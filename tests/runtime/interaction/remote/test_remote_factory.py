"""Policy addresses (``--policy openpi://HOST:PORT``, ``http://…``) to configured clients."""

from __future__ import annotations

import pytest

from runtime.interaction.remote.errors import RemoteConfigError
from runtime.interaction.remote.factory import remote_policy
from runtime.interaction.remote.openpi import OpenPIClient
from runtime.interaction.remote.openvla_oft import OpenVLAOFTClient


def test_openpi_addresses() -> None:
    client = remote_policy("openpi://127.0.0.1:8000")
    assert isinstance(client, OpenPIClient)
    assert client.uri == "ws://127.0.0.1:8000" and client.checkpoint.name == "lilo-embedded"
    client = remote_policy("wss://example.org:443/policy?checkpoint=openpi-pi05-libero&timeout_s=2.5")
    assert isinstance(client, OpenPIClient)
    assert client.uri == "wss://example.org:443/policy" and client.checkpoint.name == "openpi-pi05-libero"
    assert client.settings.call_timeout_s == 2.5


def test_openvla_oft_addresses() -> None:
    client = remote_policy("http://127.0.0.1:8777")
    assert isinstance(client, OpenVLAOFTClient)
    assert client.url == "http://127.0.0.1:8777/act" and not client.double_encode
    client = remote_policy("http://127.0.0.1:8777/act?checkpoint=openvla-oft-libero&double_encode=1")
    assert isinstance(client, OpenVLAOFTClient)
    assert client.checkpoint.name == "openvla-oft-libero" and client.double_encode


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("grpc://127.0.0.1:8080", "scheme must be openpi, ws, wss, http or https"),
        ("openpi://127.0.0.1", "needs a host and a port"),
        ("http://127.0.0.1:99999", "out of range"),
        ("openpi://127.0.0.1:8000?colour=red", r"unknown parameters \['colour'\]"),
        ("openpi://127.0.0.1:8000?double_encode=1", "OpenVLA-OFT \\(http\\) only"),
        ("http://127.0.0.1:8777?double_encode=yes", "double_encode must be 0 or 1"),
        ("http://127.0.0.1:8777?timeout_s=-1", "timeout_s must be a positive number"),
        ("http://127.0.0.1:8777?checkpoint=openpi-pi05-libero", "does not speak the openvla-oft protocol"),
        ("openpi://127.0.0.1:8000?checkpoint=nope", "unknown checkpoint 'nope'"),
    ],
)
def test_bad_addresses_are_config_errors(spec: str, message: str) -> None:
    with pytest.raises(RemoteConfigError, match=message):
        remote_policy(spec)


def test_timeout_s_bounds_the_first_call_too() -> None:
    # It used to leave the 60 s first-call limit in force, whatever timeout_s said.
    client = remote_policy("openpi://127.0.0.1:8000?timeout_s=1.5")
    assert client.settings.call_timeout(0) == client.settings.call_timeout(1) == 1.5
    client = remote_policy("http://127.0.0.1:8777?timeout_s=1.5&first_timeout_s=30&max_reply_mb=2")
    assert (client.settings.call_timeout(0), client.settings.call_timeout(1)) == (30.0, 1.5)
    assert client.settings.max_reply_bytes == 2 * 2**20
