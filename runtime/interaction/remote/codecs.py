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
import json
import math
import threading
from typing import Any

import msgpack
import numpy as np

from runtime.interaction.remote.errors import ProtocolError

_MSGPACK_REFUSED_KINDS = frozenset("VOc")
"""dtype kinds openpi refuses: structured/void, Python objects, complex."""

_JSON_REFUSED_KINDS = frozenset("VO")
"""dtype kinds whose json-numpy form would not be plain data."""


_MSGPACK_DTYPES: dict[str, np.dtype[Any]] = {}
_JSON_DTYPES: dict[str, np.dtype[Any]] = {}
"""Parsed wire descriptors per codec; few distinct ones travel, and parsing costs more than decoding."""


def _dtype(descr: str, refused: frozenset[str], cache: dict[str, np.dtype[Any]]) -> np.dtype[Any]:
    """The numpy dtype for a wire descriptor such as ``"<f4"``, refusing the given kinds."""
    dtype = cache.get(descr)
    if dtype is not None:
        return dtype
    try:
        dtype = np.dtype(descr)
    except (TypeError, ValueError) as exc:
        raise ProtocolError(f"unknown dtype descriptor {descr!r}") from exc
    if dtype.kind in refused:
        raise ProtocolError(f"refused dtype {descr!r} (kind {dtype.kind!r})")
    if len(cache) < 256:
        cache[descr] = dtype
    return dtype


def _array(
    data: Any, descr: Any, shape: Any, refused: frozenset[str], cache: dict[str, np.dtype[Any]]
) -> Any:
    """A read-only array over ``data`` (bytes), which must hold exactly ``shape`` elements of ``descr``."""
    if type(descr) is not str:
        raise ProtocolError(f"array dtype must be a descriptor string, got {descr!r}")
    dtype = _dtype(descr, refused, cache)
    if type(shape) is not list and type(shape) is not tuple:
        raise ProtocolError(f"array shape must be a list of non-negative integers, got {shape!r}")
    for n in shape:
        if type(n) is not int or n < 0:
            raise ProtocolError(f"array shape must be a list of non-negative integers, got {shape!r}")
    expected = math.prod(shape) * dtype.itemsize
    if len(data) != expected:
        raise ProtocolError(
            f"array of shape {tuple(shape)} and dtype {descr!r} needs {expected} bytes, got {len(data)}"
        )
    return np.ndarray(shape, dtype, buffer=data)


def _json_default(obj: Any) -> Any:
    """json-numpy's object form of a numpy array or scalar; anything else is not JSON data."""
    if isinstance(obj, np.ndarray | np.generic):
        if obj.dtype.kind in _JSON_REFUSED_KINDS:
            raise ValueError(f"cannot encode an array of dtype {obj.dtype} for the wire")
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
    encoded = obj["__numpy__"]
    if not isinstance(encoded, str):
        raise ProtocolError("json-numpy object needs a base64 string '__numpy__'")
    try:
        data = base64.b64decode(encoded, validate=True)
    except binascii.Error as exc:
        raise ProtocolError(f"json-numpy '__numpy__' is not valid base64: {exc}") from exc
    arr = _array(data, obj.get("dtype"), obj.get("shape"), _JSON_REFUSED_KINDS, _JSON_DTYPES)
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
        ProtocolError: the text is not JSON, nests too deeply for the decoder, or holds a malformed
            json-numpy object.
    """
    try:
        return json.loads(text, object_hook=_json_hook)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ProtocolError(f"reply is not valid JSON: {exc}") from exc
    except RecursionError as exc:
        raise ProtocolError("reply nests JSON arrays or objects too deeply to decode") from exc


def _msgpack_default(obj: Any) -> Any:
    """openpi's map form of a numpy array or scalar (keys are msgpack bin, not str)."""
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in _MSGPACK_REFUSED_KINDS:
            raise ValueError(f"cannot encode an array of dtype {obj.dtype} for the wire")
        if not obj.flags.c_contiguous:
            obj = obj.copy(order="C")
        # A memoryview of a C-contiguous array packs as bin without the copy tobytes() would make.
        return {b"__ndarray__": True, b"data": obj.data, b"dtype": obj.dtype.str, b"shape": obj.shape}
    if isinstance(obj, np.generic):
        if obj.dtype.kind in _MSGPACK_REFUSED_KINDS:
            raise ValueError(f"cannot encode an array of dtype {obj.dtype} for the wire")
        return {b"__npgeneric__": True, b"data": obj.item(), b"dtype": obj.dtype.str}
    raise TypeError(f"object of type {type(obj).__name__} cannot be packed")


def _msgpack_hook(obj: dict[Any, Any]) -> Any:
    if b"__ndarray__" in obj:
        data = obj.get(b"data")
        if type(data) is not bytes:
            raise ProtocolError("'__ndarray__' map needs bin 'data'")
        return _array(data, obj.get(b"dtype"), obj.get(b"shape"), _MSGPACK_REFUSED_KINDS, _MSGPACK_DTYPES)
    if b"__npgeneric__" in obj:
        descr, value = obj.get(b"dtype"), obj.get(b"data")
        if not isinstance(descr, str) or not isinstance(value, bool | int | float):
            raise ProtocolError("'__npgeneric__' map needs str 'dtype' and a numeric 'data'")
        try:
            return _dtype(descr, _MSGPACK_REFUSED_KINDS, _MSGPACK_DTYPES).type(value)
        except (OverflowError, ValueError, TypeError) as exc:
            raise ProtocolError(f"'__npgeneric__' value {value!r} does not fit dtype {descr!r}") from exc
    return obj


_PACKERS = threading.local()
"""One msgpack Packer per thread: building one per message costs more than packing a small reply."""


def msgpack_packb(obj: Any) -> bytes:
    """Pack ``obj`` with msgpack, numpy arrays and scalars in openpi's ``__ndarray__`` form.

    Raises:
        TypeError: ``obj`` holds something msgpack cannot pack.
        ValueError: an array has a void, object or complex dtype (openpi refuses those too).
    """
    packer = getattr(_PACKERS, "packer", None)
    if packer is None:
        packer = _PACKERS.packer = msgpack.Packer(default=_msgpack_default)
    packed: bytes = packer.pack(obj)  # a failed pack leaves the packer's buffer empty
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
        # msgpack's StackError (too deeply nested) is a ValueError too.
        raise ProtocolError(f"reply is not valid msgpack: {exc}") from exc
    except RecursionError as exc:
        raise ProtocolError("reply nests msgpack maps or arrays too deeply to decode") from exc
