"""Wire codecs for policy servers: json-numpy (OpenVLA-OFT) and openpi's msgpack-numpy.

Both are written from the format descriptions (json-numpy 2.x, openpi-client's ``msgpack_numpy``), not
from their code, and neither patches a library globally. Decoded arrays are read-only views of the
received bytes: copy them before changing them. Malformed input raises :class:`ProtocolError`.

This module imports only numpy, msgpack and the standard library, so that it also runs in the
numpy<2 environment that ``openpi-client`` needs (the codec benchmark imports it there).
"""

from __future__ import annotations

import base64
import binascii
import functools
import json
import math
from typing import Any

import msgpack
import numpy as np

from runtime.interaction.remote.errors import ProtocolError

_MSGPACK_REFUSED_KINDS = frozenset("VOc")
"""dtype kinds openpi refuses: structured/void, Python objects, complex."""

_JSON_REFUSED_KINDS = frozenset("VO")
"""dtype kinds whose json-numpy form would not be plain data."""


@functools.lru_cache(maxsize=64)
def _dtype(descr: str, refused: frozenset[str]) -> np.dtype[Any]:
    """The numpy dtype for a wire descriptor such as ``"<f4"``, refusing the given kinds."""
    try:
        dtype = np.dtype(descr)
    except (TypeError, ValueError) as exc:
        raise ProtocolError(f"unknown dtype descriptor {descr!r}") from exc
    if dtype.kind in refused or dtype.fields is not None:
        raise ProtocolError(f"refused dtype {descr!r} (kind {dtype.kind!r})")
    return dtype


def _shape(raw: Any) -> tuple[int, ...]:
    """A validated shape from its wire form (a list of non-negative integers)."""
    if not isinstance(raw, list | tuple) or not all(type(n) is int and n >= 0 for n in raw):
        raise ProtocolError(f"array shape must be a list of non-negative integers, got {raw!r}")
    return tuple(raw)


def _from_bytes(data: bytes, dtype: np.dtype[Any], shape: tuple[int, ...]) -> np.ndarray[Any, Any]:
    """A read-only array over ``data``, which must hold exactly ``shape`` elements of ``dtype``."""
    expected = math.prod(shape) * dtype.itemsize
    if len(data) != expected:
        raise ProtocolError(
            f"array of shape {shape} and dtype {dtype.str!r} needs {expected} bytes, got {len(data)}"
        )
    return np.frombuffer(data, dtype=dtype).reshape(shape)


def _check_encodable(obj: np.ndarray[Any, Any] | np.generic, refused: frozenset[str]) -> None:
    if obj.dtype.kind in refused or obj.dtype.fields is not None:
        raise ValueError(f"cannot encode an array of dtype {obj.dtype} for the wire")


def _json_default(obj: Any) -> Any:
    """json-numpy's object form of a numpy array or scalar; anything else is not JSON data."""
    if isinstance(obj, np.ndarray | np.generic):
        _check_encodable(obj, _JSON_REFUSED_KINDS)
        arr = np.asarray(obj)
        if not arr.flags.c_contiguous:
            arr = arr.copy(order="C")
        return {
            "__numpy__": base64.b64encode(arr.data).decode("ascii"),
            "dtype": arr.dtype.str,
            "shape": list(arr.shape),
        }
    raise TypeError(f"object of type {type(obj).__name__} is not JSON serialisable")


def _json_hook(obj: dict[str, Any]) -> Any:
    if "__numpy__" not in obj:
        return obj
    encoded, descr = obj["__numpy__"], obj.get("dtype")
    if not isinstance(encoded, str) or not isinstance(descr, str):
        raise ProtocolError("json-numpy object needs a base64 string '__numpy__' and a string 'dtype'")
    try:
        data = base64.b64decode(encoded, validate=True)
    except binascii.Error as exc:
        raise ProtocolError(f"json-numpy '__numpy__' is not valid base64: {exc}") from exc
    arr = _from_bytes(data, _dtype(descr, _JSON_REFUSED_KINDS), _shape(obj.get("shape")))
    # json-numpy decodes an empty shape to a numpy scalar.
    return arr[()] if arr.ndim == 0 else arr


def json_dumps(obj: Any) -> str:
    """Encode ``obj`` as JSON, numpy arrays and scalars as json-numpy objects.

    Raises:
        TypeError: ``obj`` holds something that is neither JSON data nor numpy.
        ValueError: an array has an object or structured dtype.
    """
    return json.dumps(obj, default=_json_default)


def json_loads(text: str | bytes) -> Any:
    """Decode JSON text, turning json-numpy objects back into read-only arrays (scalars for shape ``[]``).

    Raises:
        ProtocolError: the text is not JSON or holds a malformed json-numpy object.
    """
    try:
        return json.loads(text, object_hook=_json_hook)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ProtocolError(f"reply is not valid JSON: {exc}") from exc


def _msgpack_default(obj: Any) -> Any:
    """openpi's map form of a numpy array or scalar (keys are msgpack bin, not str)."""
    if isinstance(obj, np.ndarray):
        _check_encodable(obj, _MSGPACK_REFUSED_KINDS)
        if not obj.flags.c_contiguous:
            obj = obj.copy(order="C")
        # A memoryview of a C-contiguous array packs as bin without the copy tobytes() would make.
        return {b"__ndarray__": True, b"data": obj.data, b"dtype": obj.dtype.str, b"shape": obj.shape}
    if isinstance(obj, np.generic):
        _check_encodable(obj, _MSGPACK_REFUSED_KINDS)
        return {b"__npgeneric__": True, b"data": obj.item(), b"dtype": obj.dtype.str}
    raise TypeError(f"object of type {type(obj).__name__} cannot be packed")


def _msgpack_hook(obj: dict[Any, Any]) -> Any:
    if b"__ndarray__" in obj:
        data, descr = obj.get(b"data"), obj.get(b"dtype")
        if not isinstance(data, bytes) or not isinstance(descr, str):
            raise ProtocolError("'__ndarray__' map needs bin 'data' and str 'dtype'")
        return _from_bytes(data, _dtype(descr, _MSGPACK_REFUSED_KINDS), _shape(obj.get(b"shape")))
    if b"__npgeneric__" in obj:
        descr, value = obj.get(b"dtype"), obj.get(b"data")
        if not isinstance(descr, str) or not isinstance(value, bool | int | float):
            raise ProtocolError("'__npgeneric__' map needs str 'dtype' and a numeric 'data'")
        try:
            return _dtype(descr, _MSGPACK_REFUSED_KINDS).type(value)
        except (OverflowError, ValueError, TypeError) as exc:
            raise ProtocolError(f"'__npgeneric__' value {value!r} does not fit dtype {descr!r}") from exc
    return obj


def msgpack_packb(obj: Any) -> bytes:
    """Pack ``obj`` with msgpack, numpy arrays and scalars in openpi's ``__ndarray__`` form.

    Raises:
        TypeError: ``obj`` holds something msgpack cannot pack.
        ValueError: an array has a void, object or complex dtype (openpi refuses those too).
    """
    packed: bytes = msgpack.packb(obj, default=_msgpack_default)
    return packed


def msgpack_unpackb(data: bytes) -> Any:
    """Unpack openpi msgpack bytes, turning ``__ndarray__``/``__npgeneric__`` maps back into numpy.

    Raises:
        ProtocolError: the bytes are not msgpack or hold a malformed array map.
    """
    try:
        return msgpack.unpackb(data, object_hook=_msgpack_hook)
    except ProtocolError:
        raise
    except (ValueError, TypeError, msgpack.UnpackException) as exc:
        raise ProtocolError(f"reply is not valid msgpack: {exc}") from exc
