"""An openpi websocket policy server for ``pi05_libero`` requests, built on the real ``openpi-client``.

Run under the interpreter of a venv with ``openpi-client`` installed (it pins numpy<2):

    python openpi_libero_server.py LOG_PATH

It prints ``listening PORT`` once it listens on 127.0.0.1, then serves as openpi's
``src/openpi/serving/websocket_policy_server.py`` does: the msgpack metadata frame first, then one
``openpi_client.msgpack_numpy`` reply per request; ``GET /healthz`` answers ``OK``; a failed inference
sends its traceback as a text frame and closes with 1011.

The policy is a stand-in for the checkpoint: it reads its input exactly as openpi's
``LiberoInputs`` (``src/openpi/policies/libero_policy.py``) and the stock LIBERO client
(``examples/libero/main.py``) shape it, and fails on anything else; it records each request (one JSON
line in LOG_PATH) and answers a known chunk: 10 steps of +0.2 normalised OSC units up (dz), nothing
else, gripper -1 (open).
"""

from __future__ import annotations

import asyncio
import http
import json
import sys
import time
import traceback
from typing import Any

import numpy as np
import websockets.asyncio.server as server
import websockets.frames
from openpi_client import msgpack_numpy

KEYS = {"observation/image", "observation/wrist_image", "observation/state", "prompt"}
DZ_UNITS = 0.2
HORIZON = 10


def _image(data: dict[str, Any], key: str) -> np.ndarray:
    image = data[key]
    if not isinstance(image, np.ndarray) or image.dtype != np.uint8 or image.shape != (224, 224, 3):
        got = f"{image.dtype} {image.shape}" if isinstance(image, np.ndarray) else type(image).__name__
        raise ValueError(f"{key} must be a (224, 224, 3) uint8 image as the LIBERO client sends, got {got}")
    return image


def infer(data: dict[str, Any], log: Any) -> dict[str, Any]:
    """What the stand-in pi05_libero answers for one request (raises on a malformed one)."""
    if set(data) != KEYS:
        raise KeyError(f"request keys {sorted(data)} are not pi05_libero's {sorted(KEYS)}")
    base, wrist = _image(data, "observation/image"), _image(data, "observation/wrist_image")
    state = data["observation/state"]
    if not isinstance(state, np.ndarray) or state.dtype.kind != "f" or state.shape != (8,):
        raise ValueError(f"observation/state must be a float (8,) vector, got {state!r}")
    if not np.isfinite(state).all():
        raise ValueError("observation/state is not finite")
    prompt = data["prompt"]
    if not isinstance(prompt, str) or not prompt:
        raise ValueError(f"prompt must be a non-empty str, got {prompt!r}")
    record = {
        "keys": sorted(data),
        "observation/image": [base.dtype.str, list(base.shape)],
        "observation/wrist_image": [wrist.dtype.str, list(wrist.shape)],
        "observation/state": [state.dtype.str, list(state.shape), state.tolist()],
        "prompt": prompt,
        "image_mean": [float(base.mean()), float(wrist.mean())],
    }
    log.write(json.dumps(record) + "\n")
    log.flush()
    actions = np.zeros((HORIZON, 7), np.float32)
    actions[:, 2] = DZ_UNITS
    actions[:, 6] = -1.0  # LIBERO: -1 open
    return {"actions": actions}


def _health_check(connection: server.ServerConnection, request: server.Request) -> server.Response | None:
    if request.path == "/healthz":
        return connection.respond(http.HTTPStatus.OK, "OK\n")
    return None


async def main(log_path: str) -> None:
    with open(log_path, "a", encoding="utf-8") as log:

        async def handler(ws: server.ServerConnection) -> None:
            packer = msgpack_numpy.Packer()
            await ws.send(packer.pack({}))
            while True:
                try:
                    obs = msgpack_numpy.unpackb(await ws.recv())
                    started = time.monotonic()
                    action = infer(obs, log)
                    action["server_timing"] = {"infer_ms": 1000 * (time.monotonic() - started)}
                    await ws.send(packer.pack(action))
                except websockets.ConnectionClosed:
                    return
                except Exception:
                    await ws.send(traceback.format_exc())
                    await ws.close(
                        code=websockets.frames.CloseCode.INTERNAL_ERROR,
                        reason="Internal server error. Traceback included in previous frame.",
                    )
                    return

        async with server.serve(
            handler, "127.0.0.1", 0, compression=None, max_size=None, process_request=_health_check
        ) as running:
            port = next(iter(running.sockets)).getsockname()[1]
            print(f"listening {port}", flush=True)
            await running.serve_forever()


if __name__ == "__main__":
    asyncio.run(main(sys.argv[1]))
