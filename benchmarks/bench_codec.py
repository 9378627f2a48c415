"""Encode + decode time of one openpi exchange with lilo's codec and with openpi-client's, side by side.

The exchange: a request of two 224x224 RGB uint8 images, an 8-D float64 state and a prompt, and its
reply of a (10, 7) float32 action chunk with timing maps. One iteration packs the request, unpacks it,
packs the reply and unpacks it, as client and server do between them. Both codecs run in the same
process (openpi-client pins numpy<2, so this runs under the interpreter named by ``LILO_OPENPI_PYTHON``;
started from another interpreter it re-executes itself there). lilo's codec is imported straight from
the source tree: it needs only numpy and msgpack.

Usage: ``python benchmarks/bench_codec.py [--iterations N] [--repeats R] [--max-ratio X]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]


def _exchange() -> tuple[dict[str, Any], dict[str, Any]]:
    import numpy as np

    rng = np.random.default_rng(0)
    request = {
        "observation/image": rng.integers(0, 256, (224, 224, 3), dtype=np.uint8),
        "observation/wrist_image": rng.integers(0, 256, (224, 224, 3), dtype=np.uint8),
        "observation/state": rng.normal(size=8),
        "prompt": "put the black bowl on the plate",
    }
    reply = {
        "actions": rng.normal(size=(10, 7)).astype(np.float32),
        "policy_timing": {"infer_ms": 88.1},
        "server_timing": {"infer_ms": 90.2, "prev_total_ms": 101.7},
    }
    return request, reply


def _round_trip(
    pack: Callable[[Any], bytes], unpack: Callable[[bytes], Any], request: Any, reply: Any
) -> None:
    unpack(pack(request))
    unpack(pack(reply))


def _time_per_exchange_us(
    codec: tuple[Callable[[Any], bytes], Callable[[bytes], Any]], iterations: int
) -> float:
    pack, unpack = codec
    request, reply = _exchange()
    started = time.perf_counter()
    for _ in range(iterations):
        _round_trip(pack, unpack, request, reply)
    return 1e6 * (time.perf_counter() - started) / iterations


def _check_agreement(ours: Any, theirs: Any) -> None:
    """Both codecs produce the same bytes and decode each other's output (a benchmark of equals)."""
    import numpy as np

    request, reply = _exchange()
    for message in (request, reply):
        assert ours[0](message) == theirs[0](message), "the codecs disagree on the wire bytes"
        decoded = ours[1](theirs[0](message))
        for key, value in message.items():
            if isinstance(value, np.ndarray):
                assert np.array_equal(decoded[key], value) and decoded[key].dtype == value.dtype, key


def main(argv: list[str] | None = None) -> int:
    """Print both codecs' times and their ratio; exit 1 when ``--max-ratio`` is exceeded."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=400, help="exchanges per timing (default 400)")
    parser.add_argument("--repeats", type=int, default=9, help="interleaved timings per codec (default 9)")
    parser.add_argument("--max-ratio", type=float, help="fail when lilo/openpi-client exceeds this")
    args = parser.parse_args(argv)

    try:
        from openpi_client import msgpack_numpy
    except ImportError:
        other = os.environ.get("LILO_OPENPI_PYTHON")
        if other and os.path.abspath(other) != os.path.abspath(sys.executable):
            os.execv(other, [other, __file__, *(sys.argv[1:] if argv is None else argv)])
        print("bench_codec: openpi-client is not importable; set LILO_OPENPI_PYTHON", file=sys.stderr)
        return 2
    import msgpack
    import numpy as np

    sys.path.insert(0, str(ROOT))
    from runtime.interaction.remote import codecs

    ours = (codecs.msgpack_packb, codecs.msgpack_unpackb)
    # openpi-client's own usage: one Packer kept per connection, unpackb per message.
    theirs = (msgpack_numpy.Packer().pack, msgpack_numpy.unpackb)
    _check_agreement(ours, theirs)

    times: dict[str, list[float]] = {"lilo": [], "openpi-client": []}
    for _ in range(args.repeats):
        times["lilo"].append(_time_per_exchange_us(ours, args.iterations))
        times["openpi-client"].append(_time_per_exchange_us(theirs, args.iterations))
    ratio = statistics.median(times["lilo"]) / statistics.median(times["openpi-client"])
    best_ratio = min(times["lilo"]) / min(times["openpi-client"])
    versions = f"python {sys.version.split()[0]}, numpy {np.__version__}, msgpack {msgpack.version}"
    print(f"{versions}; {args.repeats} x {args.iterations} exchanges (encode + decode, request + reply)")
    print(f"{'codec':<15}{'median us':>12}{'min us':>10}{'max us':>10}")
    for name, values in times.items():
        print(f"{name:<15}{statistics.median(values):>12.1f}{min(values):>10.1f}{max(values):>10.1f}")
    print(f"ratio lilo / openpi-client: {ratio:.3f} of medians, {best_ratio:.3f} of minima (target <= 1.2)")
    if args.max_ratio is not None and ratio > args.max_ratio:
        print(f"bench_codec: ratio {ratio:.3f} exceeds {args.max_ratio}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
