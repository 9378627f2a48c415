"""The wire codecs: golden vectors, round trips, read-only results, refusals, malformed input, and
interoperation with openpi-client's own codec (when its numpy<2 interpreter is available)."""

from __future__ import annotations

import base64
import json
import os
import subprocess
import textwrap
from pathlib import Path
from typing import Any

import msgpack
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from runtime.interaction.remote.codecs import json_dumps, json_loads, msgpack_packb, msgpack_unpackb
from runtime.interaction.remote.errors import ProtocolError

ROOT = Path(__file__).resolve().parents[4]

GOLDEN_MSGPACK = bytes.fromhex(
    "84 c4 0b 5f5f6e6461727261795f5f c3 c4 04 64617461 c4 02 0102 c4 05 6474797065 a3 7c7531"
    " c4 05 7368617065 91 02"
)


def test_json_numpy_golden_vector() -> None:
    assert json.loads(json_dumps(np.array([1, 2], np.uint8))) == {
        "__numpy__": "AQI=",
        "dtype": "|u1",
        "shape": [2],
    }
    decoded = json_loads('{"__numpy__": "AQI=", "dtype": "|u1", "shape": [2]}')
    assert decoded.dtype == np.uint8 and decoded.tolist() == [1, 2]


def test_msgpack_golden_vector() -> None:
    assert len(GOLDEN_MSGPACK) == 45
    assert msgpack_packb(np.array([1, 2], np.uint8)) == GOLDEN_MSGPACK
    decoded = msgpack_unpackb(GOLDEN_MSGPACK)
    assert decoded.dtype == np.uint8 and decoded.tolist() == [1, 2]


ARRAYS = [
    np.arange(24, dtype=np.uint8).reshape(2, 4, 3),
    np.linspace(-1, 1, 10, dtype=np.float32),
    np.random.default_rng(0).normal(size=(10, 7)),
    np.zeros((0, 7)),
    np.array([True, False]),
    np.arange(12.0).reshape(3, 4)[::-1, ::2],  # not contiguous
    np.arange(6, dtype=">i4"),  # big-endian keeps its byte order
]


@pytest.mark.parametrize("arr", ARRAYS, ids=lambda a: f"{a.dtype.str}{a.shape}")
@pytest.mark.parametrize("codec", ["json", "msgpack"])
def test_round_trip_is_exact_and_read_only(arr: np.ndarray[Any, Any], codec: str) -> None:
    if codec == "json":
        out = json_loads(json_dumps({"a": arr}))["a"]
    else:
        out = msgpack_unpackb(msgpack_packb({"a": arr}))["a"]
    assert out.dtype == arr.dtype and out.shape == arr.shape
    np.testing.assert_array_equal(out, arr)
    assert not out.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        out[...] = 0


def test_scalars_and_nested_data() -> None:
    data = {"s": np.float32(2.5), "i": np.int64(-3), "b": np.bool_(True), "text": "x", "list": [1, 2.0, None]}
    for out in (json_loads(json_dumps(data)), msgpack_unpackb(msgpack_packb(data))):
        assert out["s"] == np.float32(2.5) and type(out["s"]) is np.float32
        assert out["i"] == -3 and type(out["i"]) is np.int64
        assert type(out["b"]) is np.bool_ and out["b"]
        assert out["text"] == "x" and out["list"] == [1, 2.0, None]
    # json-numpy turns a 0-d array into a scalar, as json-numpy itself does.
    assert type(json_loads(json_dumps(np.array(1.5)))) is np.float64
    zero_d = msgpack_unpackb(msgpack_packb(np.array(1.5)))
    assert zero_d.shape == () and zero_d == 1.5


def test_npgeneric_wire_form() -> None:
    raw = msgpack.unpackb(msgpack_packb(np.float32(2.5)))
    assert raw == {b"__npgeneric__": True, b"data": 2.5, b"dtype": "<f4"}


@pytest.mark.parametrize("arr", [np.array([1 + 2j]), np.array([object()]), np.zeros(2, dtype="i4,f4")])
def test_msgpack_refuses_complex_object_and_structured(arr: np.ndarray[Any, Any]) -> None:
    with pytest.raises(ValueError, match="cannot encode"):
        msgpack_packb({"x": arr})


def test_json_refuses_object_arrays_and_foreign_types() -> None:
    with pytest.raises(ValueError, match="cannot encode"):
        json_dumps(np.array([object()]))
    with pytest.raises(TypeError, match="set"):
        json_dumps({1, 2})


def _ndarray_map(data: bytes, dtype: str, shape: Any) -> bytes:
    return bytes(msgpack.packb({b"__ndarray__": True, b"data": data, b"dtype": dtype, b"shape": shape}))


@pytest.mark.parametrize(
    ("payload", "message"),
    [
        (_ndarray_map(b"\x01\x02\x03", "|u1", [2]), "needs 2 bytes, got 3"),
        (_ndarray_map(b"\x00" * 16, "<c8", [1]), "refused dtype"),
        (_ndarray_map(b"\x00" * 8, "|O", [1]), "refused dtype"),
        (_ndarray_map(b"\x00", "not-a-dtype", [1]), "unknown dtype"),
        (_ndarray_map(b"\x00", "|u1", [-1]), "non-negative integers"),
        (_ndarray_map(b"\x00", "|u1", "1"), "non-negative integers"),
        (
            bytes(msgpack.packb({b"__ndarray__": True, b"data": "text", b"dtype": "|u1", b"shape": [4]})),
            "bin 'data'",
        ),
        (bytes(msgpack.packb({b"__npgeneric__": True, b"data": 300, b"dtype": "|u1"})), "does not fit"),
        (b"\xc1", "not valid msgpack"),
        (b"\x92\x01", "not valid msgpack"),
    ],
)
def test_msgpack_malformed_input_is_a_protocol_error(payload: bytes, message: str) -> None:
    with pytest.raises(ProtocolError, match=message):
        msgpack_unpackb(payload)


def test_str_keyed_ndarray_map_is_not_an_array() -> None:
    # openpi decodes only bin keys; a str-keyed look-alike stays a plain map.
    payload = msgpack.packb({"__ndarray__": True, "data": b"\x01", "dtype": "|u1", "shape": [1]})
    assert isinstance(msgpack_unpackb(payload), dict)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('{"__numpy__": "AQI", "dtype": "|u1", "shape": [2]}', "not valid base64"),
        ('{"__numpy__": "AQID", "dtype": "|u1", "shape": [2]}', "needs 2 bytes, got 3"),
        ('{"__numpy__": "AQI=", "dtype": "|O", "shape": [2]}', "refused dtype"),
        ('{"__numpy__": 5, "dtype": "|u1", "shape": [2]}', "base64 string"),
        ('{"__numpy__": "AQI=", "dtype": "|u1"}', "non-negative integers"),
        ("[1, 2", "not valid JSON"),
    ],
)
def test_json_malformed_input_is_a_protocol_error(text: str, message: str) -> None:
    with pytest.raises(ProtocolError, match=message):
        json_loads(text)


@settings(max_examples=60, deadline=None)
@given(
    hnp.arrays(
        dtype=st.sampled_from([np.uint8, np.int32, np.float32, np.float64, np.bool_]),
        shape=hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=5),
    )
)
def test_property_round_trips(arr: np.ndarray[Any, Any]) -> None:
    out = msgpack_unpackb(msgpack_packb(arr))
    np.testing.assert_array_equal(out, arr)
    assert out.dtype == arr.dtype and out.shape == arr.shape
    via_json = json_loads(json_dumps(arr))
    np.testing.assert_array_equal(np.asarray(via_json), arr)
    if arr.ndim:
        b64 = json.loads(json_dumps(arr))["__numpy__"]
        assert base64.b64decode(b64) == arr.tobytes()


OPENPI_PYTHON = os.environ.get("LILO_OPENPI_PYTHON")

_INTEROP_SCRIPT = textwrap.dedent(
    """
    import sys
    import numpy as np
    from openpi_client import msgpack_numpy as theirs
    sys.path.insert(0, sys.argv[1])
    from runtime.interaction.remote import codecs as ours

    obs = {
        "observation/image": np.arange(224 * 224 * 3, dtype=np.uint8).reshape(224, 224, 3),
        "observation/state": np.linspace(-1, 1, 8),
        "scalar": np.float32(0.25),
        "prompt": "pick up the bowl",
    }
    for encode, decode in ((theirs.packb, ours.msgpack_unpackb), (ours.msgpack_packb, theirs.unpackb)):
        out = decode(encode(obs))
        assert out.keys() == obs.keys(), out.keys()
        for k in ("observation/image", "observation/state"):
            assert out[k].dtype == obs[k].dtype and (out[k] == obs[k]).all(), k
        assert out["scalar"] == np.float32(0.25) and type(out["scalar"]) is np.float32
        assert out["prompt"] == obs["prompt"]
    assert ours.msgpack_packb(obs) == theirs.packb(obs)
    print("interop ok")
    """
)


@pytest.mark.skipif(
    not OPENPI_PYTHON, reason="LILO_OPENPI_PYTHON (an interpreter with openpi-client) not set"
)
def test_interoperates_with_openpi_client_codec() -> None:
    assert OPENPI_PYTHON is not None
    done = subprocess.run(
        [OPENPI_PYTHON, "-c", _INTEROP_SCRIPT, str(ROOT)], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr
    assert "interop ok" in done.stdout
