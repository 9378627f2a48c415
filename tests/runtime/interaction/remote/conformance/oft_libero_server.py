"""An OpenVLA-OFT ``POST /act`` server for LIBERO requests, built on the real ``json-numpy``.

    python oft_libero_server.py LOG_PATH

It prints ``listening PORT`` once it listens on 127.0.0.1, then serves as OpenVLA-OFT's
``vla-scripts/deploy.py`` does: a JSON body decoded by ``json_numpy`` (or ``{"encoded": ...}``,
decoded twice), the reply a ``json_numpy`` list of arrays, the JSON string ``"error"`` (status 200)
when inference fails.

The policy is a stand-in for the checkpoint: it reads its input as ``get_vla_action`` and
``prepare_images_for_vla`` (``experiments/robot/openvla_utils.py``) do and as the LIBERO eval
(``experiments/robot/libero/run_libero_eval.py``) builds it, and fails on anything else; it records
each request (one JSON line in LOG_PATH) and answers a known chunk: 8 steps of +0.2 normalised OSC
units up (dz), nothing else, RLDS gripper 1 (open).
"""

from __future__ import annotations

import json
import sys
import traceback
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import json_numpy
import numpy as np

KEYS = {"full_image", "wrist_image", "state", "instruction"}
DZ_UNITS = 0.2
CHUNK = 8


def _image(obs: dict[str, Any], key: str) -> np.ndarray:
    image = obs[key]
    # prepare_images_for_vla's check: a numpy (H, W, 3) uint8 array; any size (it resizes to 224).
    assert isinstance(image, np.ndarray), f"{key}: {type(image).__name__} is not a numpy array"
    assert image.ndim == 3 and image.shape[-1] == 3, f"{key}: shape {image.shape} is not (H, W, 3)"
    assert image.dtype == np.uint8, f"{key}: dtype {image.dtype} is not uint8"
    return image


def infer(obs: dict[str, Any], log: Any) -> list[np.ndarray]:
    """What the stand-in OpenVLA-OFT LIBERO checkpoint answers for one request (raises on bad input)."""
    if set(obs) != KEYS:
        raise KeyError(f"request keys {sorted(obs)} are not the LIBERO eval's {sorted(KEYS)}")
    full = _image(obs, "full_image")
    wrists = [_image(obs, k) for k in obs if "wrist" in k]
    state = obs["state"]
    assert isinstance(state, np.ndarray) and state.dtype.kind == "f" and state.shape == (8,), state
    assert np.isfinite(state).all()
    instruction = obs["instruction"]
    assert isinstance(instruction, str) and instruction, instruction
    prompt = f"In: What action should the robot take to {instruction.lower()}?\nOut:"
    record = {
        "keys": list(obs),
        "full_image": [full.dtype.str, list(full.shape)],
        "wrist_image": [wrists[0].dtype.str, list(wrists[0].shape)],
        "state": [state.dtype.str, list(state.shape), state.tolist()],
        "instruction": instruction,
        "prompt": prompt,
    }
    log.write(json.dumps(record) + "\n")
    log.flush()
    action = np.zeros(7)
    action[2] = DZ_UNITS
    action[6] = 1.0  # RLDS: 1 open
    return [action.copy() for _ in range(CHUNK)]


def main(log_path: str) -> None:
    log = open(log_path, "a", encoding="utf-8")  # noqa: SIM115 (held for the server's life)

    class Handler(BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"

        def log_message(self, format: str, *args: Any) -> None:
            pass

        def do_POST(self) -> None:
            body = self.rfile.read(int(self.headers["Content-Length"]))
            try:
                payload = json_numpy.loads(body)
                if "encoded" in payload:
                    assert len(payload) == 1, "encoded must be the only key"
                    payload = json_numpy.loads(payload["encoded"])
                answer = json_numpy.dumps(infer(payload, log))
            except Exception:
                traceback.print_exc()
                answer = json.dumps("error")
            data = answer.encode()
            self.send_response(200)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)

    httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    print(f"listening {httpd.server_address[1]}", flush=True)
    httpd.serve_forever()


if __name__ == "__main__":
    main(sys.argv[1])
