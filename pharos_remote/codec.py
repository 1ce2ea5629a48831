"""Values and gymnasium spaces <-> strict JSON (the remote protocol's data layer).

Only data crosses the network: nothing here imports, evaluates or unpickles anything it receives.

Values (observations, actions, rewards, infos, reset options) are encoded by :func:`encode_value`
into plain JSON values. JSON-native values pass unchanged (``None``, ``bool``, ``int``, ``str``,
finite ``float``, ``list``, ``dict`` with ``str`` keys); everything else becomes a *tagged object*,
a JSON object with exactly one key that starts with ``$``:

========================================  =================================================
``{"$nd": [dtype, shape, data]}``          numpy array, ``data`` the flat C-order list
``{"$b64": [dtype, shape, base64]}``       numpy array as raw bytes (``dtype`` has its byte
                                           order, e.g. ``"<f4"``, ``"|u1"``); used for arrays
                                           of ``BINARY_MIN_SIZE`` or more elements and frames
``{"$np": [dtype, value]}``                numpy scalar (``np.float32(0.5)``, ``np.int64(3)``)
``{"$f": "nan" | "inf" | "-inf"}``         a non-finite float (strict JSON has no NaN)
``{"$tuple": [items]}``                    a tuple (so tuple observations stay tuples)
``{"$dict": [[key, value], ...]}``         a dict whose keys are not all strings, or a dict
                                           that would look like a tagged object
``{"$bytes": base64}``                     ``bytes``
========================================  =================================================

Inside ``$nd`` data a non-finite element is written as the string ``"nan"``, ``"inf"`` or
``"-inf"``. Floats are written by Python's ``repr`` of their float64 value, which is the shortest
text that reads back to the same float64; a float32 (or float16) converts to float64 exactly, so
it reads back bit-for-bit after the cast to its dtype. Only bool, integer and float dtypes are
accepted (no object, string or complex arrays).

Anything else (a custom object in ``info``) is sent as its ``repr`` string, with a warning logged
once per type, so one odd info value never loses a step's result.

Spaces are encoded by :func:`encode_space` as ``{"space": "Box", ...}`` objects (see
``docs/remote_protocol.md``) and rebuilt by :func:`decode_space`; Discrete, Box, MultiDiscrete,
MultiBinary, Tuple and Dict (nested freely) are supported.
"""

from __future__ import annotations

import base64
import json
import logging
import math
from typing import Any

import numpy as np
from gymnasium import spaces

__all__ = [
    "BINARY_MIN_SIZE",
    "CodecError",
    "decode_space",
    "decode_value",
    "dumps",
    "encode_space",
    "encode_value",
    "loads",
]

logger = logging.getLogger(__name__)

#: arrays with at least this many elements travel as base64 of their raw bytes
BINARY_MIN_SIZE = 4096

_ALLOWED_KINDS = frozenset("biuf")
_NONFINITE = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}
_warned_types: set[type] = set()


class CodecError(ValueError):
    """A value or space that cannot be encoded, or JSON that does not decode to one."""


# --------------------------------------------------------------------------- values: encode


def _float_token(x: float):
    if x != x:
        return "nan"
    return "inf" if x > 0 else "-inf"


def _encode_array(array: np.ndarray, binary: bool | None = None) -> dict:
    dtype = array.dtype
    if dtype.kind not in _ALLOWED_KINDS:
        raise CodecError(f"cannot send a numpy array of dtype {dtype} (only bool, int, uint, float)")
    if binary is None:
        binary = array.size >= BINARY_MIN_SIZE
    shape = list(array.shape)
    if binary:
        data = base64.b64encode(np.ascontiguousarray(array).tobytes()).decode("ascii")
        return {"$b64": [dtype.str, shape, data]}
    flat = array.ravel().tolist()
    if dtype.kind == "f" and not np.isfinite(array).all():
        flat = [v if math.isfinite(v) else _float_token(v) for v in flat]
    return {"$nd": [dtype.name, shape, flat]}


def encode_value(value: Any, *, binary: bool | None = None) -> Any:
    """``value`` as a JSON-able structure that :func:`decode_value` turns back into an equal value.

    ``binary`` forces (True) or forbids (False) the base64 form for numpy arrays at any depth;
    ``None`` chooses by size.
    """
    # the common cases first: this runs on every step
    cls = type(value)
    if cls is float:
        return value if math.isfinite(value) else {"$f": _float_token(value)}
    if cls is int or cls is bool or cls is str or value is None:
        return value
    if cls is np.ndarray:
        return _encode_array(value, binary)
    if cls is dict or cls is list or cls is tuple:
        return _encode_container(value, binary)
    return _encode_other(value, binary)


def _encode_container(value: dict | list | tuple, binary: bool | None) -> Any:
    if type(value) is list:
        return [encode_value(v, binary=binary) for v in value]
    if type(value) is tuple:
        return {"$tuple": [encode_value(v, binary=binary) for v in value]}
    if all(type(k) is str for k in value) and not (len(value) == 1 and next(iter(value))[:1] == "$"):
        return {k: encode_value(v, binary=binary) for k, v in value.items()}
    return {"$dict": [[encode_value(k, binary=binary), encode_value(v, binary=binary)] for k, v in value.items()]}


def _encode_scalar(value: np.generic) -> dict:
    dtype = value.dtype
    if dtype.kind not in _ALLOWED_KINDS:
        raise CodecError(f"cannot send a numpy scalar of dtype {dtype}")
    item = value.item()
    if dtype.kind == "f" and not math.isfinite(item):
        item = _float_token(item)
    return {"$np": [dtype.name, item]}


#: subclasses of the JSON types (IntEnum, OrderedDict, namedtuple; np.float64 is a float), in
#: the order they are tried (bool before int: a bool is an int), each -> the base type it is sent as
_JSON_BASES = (bool, int, float, str, dict, tuple, list)


def _encode_other(value: Any, binary: bool | None) -> Any:
    """Everything :func:`encode_value`'s fast path does not cover: numpy scalars and array
    subclasses, bytes, subclasses of the JSON types, and (as their repr) anything else."""
    if isinstance(value, np.generic):
        return _encode_scalar(value)
    if isinstance(value, np.ndarray):
        return _encode_array(np.asarray(value), binary)
    if isinstance(value, (bytes, bytearray)):
        return {"$bytes": base64.b64encode(bytes(value)).decode("ascii")}
    for base in _JSON_BASES:
        if isinstance(value, base):
            return encode_value(base(value), binary=binary)
    cls = type(value)
    if cls not in _warned_types:
        _warned_types.add(cls)
        logger.warning("sending a %s value as its repr string (not JSON-able)", cls.__name__)
    return repr(value)


# --------------------------------------------------------------------------- values: decode


def _dtype(name: Any) -> np.dtype:
    if not isinstance(name, str):
        raise CodecError(f"dtype must be a string, got {name!r}")
    try:
        dtype = np.dtype(name)
    except TypeError:
        raise CodecError(f"unknown dtype {name!r}") from None
    if dtype.kind not in _ALLOWED_KINDS:
        raise CodecError(f"dtype {name!r} is not allowed (only bool, int, uint, float)")
    return dtype


def _shape(shape: Any) -> tuple[int, ...]:
    if not isinstance(shape, list) or not all(type(n) is int and n >= 0 for n in shape):
        raise CodecError(f"shape must be a list of non-negative ints, got {shape!r}")
    return tuple(shape)


def _decode_nd(payload: Any) -> np.ndarray:
    if not isinstance(payload, list) or len(payload) != 3 or not isinstance(payload[2], list):
        raise CodecError("$nd must be [dtype, shape, data]")
    dtype, shape, data = _dtype(payload[0]), _shape(payload[1]), payload[2]
    if math.prod(shape) != len(data):
        raise CodecError(f"$nd: {len(data)} elements do not fill shape {list(shape)}")
    if dtype.kind == "f" and any(type(v) is str for v in data):
        data = [_NONFINITE[v] if type(v) is str and v in _NONFINITE else v for v in data]
    for v in data:
        if type(v) not in (int, float, bool):
            raise CodecError(f"$nd: element {v!r} is not a number")
    try:
        return np.array(data, dtype=dtype).reshape(shape)
    except (OverflowError, ValueError, TypeError) as error:
        raise CodecError(f"$nd: {error}") from None


def _decode_b64(payload: Any) -> np.ndarray:
    if not isinstance(payload, list) or len(payload) != 3 or not isinstance(payload[2], str):
        raise CodecError("$b64 must be [dtype, shape, base64]")
    dtype, shape = _dtype(payload[0]), _shape(payload[1])
    try:
        raw = base64.b64decode(payload[2], validate=True)
    except ValueError:
        raise CodecError("$b64: invalid base64") from None
    if len(raw) != math.prod(shape) * dtype.itemsize:
        raise CodecError(f"$b64: {len(raw)} bytes do not fill shape {list(shape)} of {dtype}")
    # a fresh, writable array in native byte order, like the sender's
    return np.frombuffer(raw, dtype=dtype).astype(dtype.newbyteorder("="), copy=True).reshape(shape)


def _decode_np(payload: Any) -> np.generic:
    if not isinstance(payload, list) or len(payload) != 2:
        raise CodecError("$np must be [dtype, value]")
    dtype, value = _dtype(payload[0]), payload[1]
    if type(value) is str and dtype.kind == "f" and value in _NONFINITE:
        value = _NONFINITE[value]
    if type(value) not in (int, float, bool):
        raise CodecError(f"$np: {value!r} is not a number")
    try:
        return dtype.type(value)
    except (OverflowError, ValueError, TypeError) as error:
        raise CodecError(f"$np: {error}") from None


def _hashable(key: Any) -> Any:
    try:
        hash(key)
    except TypeError:
        raise CodecError(f"$dict: unhashable key {key!r}") from None
    return key


def _decode_f(payload: Any) -> float:
    if payload not in _NONFINITE:
        raise CodecError(f"$f must be 'nan', 'inf' or '-inf', got {payload!r}")
    return _NONFINITE[payload]


def _decode_tuple(payload: Any) -> tuple:
    if not isinstance(payload, list):
        raise CodecError("$tuple must be a list")
    return tuple(payload)


def _decode_dict(payload: Any) -> dict:
    if not isinstance(payload, list) or not all(isinstance(p, list) and len(p) == 2 for p in payload):
        raise CodecError("$dict must be a list of [key, value] pairs")
    return {_hashable(k): v for k, v in payload}


def _decode_bytes(payload: Any) -> bytes:
    if not isinstance(payload, str):
        raise CodecError("$bytes must be a base64 string")
    try:
        return base64.b64decode(payload, validate=True)
    except ValueError:
        raise CodecError("$bytes: invalid base64") from None


#: tag -> decoder of its payload
_DECODERS = {
    "$nd": _decode_nd,
    "$f": _decode_f,
    "$np": _decode_np,
    "$tuple": _decode_tuple,
    "$dict": _decode_dict,
    "$b64": _decode_b64,
    "$bytes": _decode_bytes,
}


def _object_hook(obj: dict) -> Any:
    """json's object hook: turns tagged objects back into values (inner objects come first)."""
    if len(obj) != 1:
        return obj
    ((tag, payload),) = obj.items()
    if tag[:1] != "$":
        return obj
    decoder = _DECODERS.get(tag)
    if decoder is None:
        raise CodecError(f"unknown tag {tag!r}")
    return decoder(payload)


def _reject_constant(name: str):
    raise CodecError(f"{name} is not valid JSON")


_encoder = json.JSONEncoder(separators=(",", ":"), allow_nan=False)
_decoder = json.JSONDecoder(object_hook=_object_hook, parse_constant=_reject_constant)


def dumps(message: Any) -> bytes:
    """Compact strict JSON (UTF-8) of an already encoded structure."""
    return _encoder.encode(message).encode("utf-8")


def loads(data: bytes) -> Any:
    """Parse strict JSON, decoding tagged objects; raises :class:`CodecError` on any problem."""
    try:
        return _decoder.decode(data.decode("utf-8"))
    except CodecError:
        raise
    except UnicodeDecodeError as error:
        raise CodecError(f"not UTF-8: {error.reason} at byte {error.start}") from None
    except json.JSONDecodeError as error:
        raise CodecError(f"not valid JSON: {error.msg} at line {error.lineno} column {error.colno}") from None
    except RecursionError:
        raise CodecError("JSON nested too deeply") from None
    except (ValueError, TypeError, OverflowError) as error:
        raise CodecError(str(error)) from None


def decode_value(value: Any) -> Any:
    """Decode an encoded structure that did not come through :func:`loads` (tests, tools)."""
    return loads(dumps(value))


# --------------------------------------------------------------------------- spaces


def _array_json(array: np.ndarray) -> dict:
    return _encode_array(np.asarray(array), binary=False)


def encode_space(space: spaces.Space) -> dict:
    """A JSON-able description of ``space`` (raises :class:`CodecError` for unsupported spaces)."""
    cls = type(space)
    if cls is spaces.Discrete:
        return {"space": "Discrete", "n": int(space.n), "start": int(space.start)}
    if cls is spaces.Box:
        return {
            "space": "Box",
            "dtype": space.dtype.name,
            "shape": list(space.shape),
            "low": _array_json(space.low),
            "high": _array_json(space.high),
        }
    if cls is spaces.MultiDiscrete:
        return {
            "space": "MultiDiscrete",
            "dtype": space.dtype.name,
            "nvec": _array_json(space.nvec),
            "start": _array_json(space.start),
        }
    if cls is spaces.MultiBinary:
        n = space.n
        return {"space": "MultiBinary", "n": int(n) if np.isscalar(n) else [int(x) for x in n]}
    if cls is spaces.Tuple:
        return {"space": "Tuple", "spaces": [encode_space(s) for s in space.spaces]}
    if cls is spaces.Dict:
        for key in space.spaces:
            if type(key) is not str:
                raise CodecError(f"Dict space key {key!r} is not a string")
        return {"space": "Dict", "spaces": [[k, encode_space(s)] for k, s in space.spaces.items()]}
    raise CodecError(
        f"the remote protocol does not support {space!r} (only Discrete, Box, MultiDiscrete, MultiBinary, Tuple, Dict)"
    )


def _space_array(value: Any, what: str) -> np.ndarray:
    array = decode_value(value) if isinstance(value, dict) else value
    if not isinstance(array, np.ndarray):
        raise CodecError(f"{what} must be an encoded array")
    return array


def decode_space(data: Any) -> spaces.Space:
    """Rebuild a space from :func:`encode_space`'s description."""
    if not isinstance(data, dict) or "space" not in data:
        raise CodecError(f"not a space description: {data!r:.100}")
    kind = data["space"]
    try:
        if kind == "Discrete":
            return spaces.Discrete(int(data["n"]), start=int(data.get("start", 0)))
        if kind == "Box":
            dtype = _dtype(data["dtype"])
            shape = _shape(data["shape"])
            low = _space_array(data["low"], "Box low")
            high = _space_array(data["high"], "Box high")
            return spaces.Box(low=low.astype(dtype), high=high.astype(dtype), shape=shape, dtype=dtype)
        if kind == "MultiDiscrete":
            dtype = _dtype(data["dtype"])
            nvec = _space_array(data["nvec"], "MultiDiscrete nvec")
            start = _space_array(data["start"], "MultiDiscrete start")
            return spaces.MultiDiscrete(nvec, dtype=dtype, start=start)
        if kind == "MultiBinary":
            n = data["n"]
            return spaces.MultiBinary(n if isinstance(n, int) else [int(x) for x in n])
        if kind == "Tuple":
            return spaces.Tuple([decode_space(s) for s in data["spaces"]])
        if kind == "Dict":
            from collections import OrderedDict

            return spaces.Dict(OrderedDict((str(k), decode_space(s)) for k, s in data["spaces"]))
    except CodecError:
        raise
    except (KeyError, TypeError, ValueError, AssertionError) as error:
        raise CodecError(f"bad {kind} space description: {type(error).__name__}: {error}") from None
    raise CodecError(f"unknown space type {kind!r}")
