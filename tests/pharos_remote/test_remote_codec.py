"""The data layer of the remote protocol: values, spaces, frames and addresses (no server)."""

from __future__ import annotations

import json
import socket
import struct

import numpy as np
import pytest
from gymnasium import spaces

from pharos_remote import codec
from pharos_remote.protocol import (
    ConnectionClosed,
    FrameReader,
    FrameTimeout,
    FrameTooLarge,
    encode_frame,
    parse_address,
)


def roundtrip(value, **kwargs):
    return codec.loads(codec.dumps(codec.encode_value(value, **kwargs)))


# --------------------------------------------------------------------------- values


def test_float32_values_round_trip_bit_for_bit():
    rng = np.random.default_rng(7)
    bits = rng.integers(0, 2**32, size=20000, dtype=np.uint64).astype(np.uint32)
    values = bits.view(np.float32)
    values = values[np.isfinite(values)]
    extremes = np.array(
        [np.finfo(np.float32).max, np.finfo(np.float32).min, np.finfo(np.float32).tiny, 1e-45, -0.0, 0.1, 1 / 3],
        dtype=np.float32,
    )
    array = np.concatenate([values, extremes])
    back = roundtrip(array, binary=False)
    assert back.dtype == np.float32
    assert back.tobytes() == array.tobytes()
    # and through the repr of the float64 conversion, as the protocol specifies
    text = json.dumps(array.tolist())
    assert np.array(json.loads(text), dtype=np.float32).tobytes() == array.tobytes()


def test_float64_and_float16_arrays_round_trip_exactly(same):
    rng = np.random.default_rng(3)
    for array in (rng.normal(size=(3, 5)), rng.normal(size=7).astype(np.float16)):
        back = roundtrip(array, binary=False)
        assert same(back, array)


def test_non_finite_floats_travel_as_strict_json(same):
    value = {"f": float("nan"), "g": float("-inf"), "a": np.array([1.5, np.inf, -np.inf, np.nan], dtype=np.float32)}
    text = codec.dumps(codec.encode_value(value)).decode()
    assert "NaN" not in text and "Infinity" not in text
    assert text == ('{"f":{"$f":"nan"},"g":{"$f":"-inf"},"a":{"$nd":["float32",[4],[1.5,"inf","-inf","nan"]]}}')
    back = codec.loads(text.encode())
    assert same(back, value)


def test_numpy_scalars_tuples_and_odd_dicts_keep_their_types(same):
    value = {
        "f32": np.float32(0.1),
        "i64": np.int64(-3),
        "u8": np.uint8(200),
        "b": np.bool_(True),
        "tuple": (1, (2.5, "x"), [None, False]),
        "int_keys": {0: "a", 2: (3,)},
        "lookalike": {"$nd": [1, 2]},
        "bytes": b"\x00\xff",
        "empty": np.zeros((0, 3), dtype=np.int32),
        "scalar_array": np.array(5, dtype=np.int16),
    }
    back = roundtrip(value)
    assert same(back, value)


def test_big_arrays_travel_as_base64_and_small_as_lists(same):
    big = np.arange(codec.BINARY_MIN_SIZE, dtype=np.uint8).reshape(64, -1)
    small = np.arange(6, dtype=np.int32).reshape(2, 3)
    assert list(codec.encode_value(big)) == ["$b64"]
    assert codec.encode_value(small) == {"$nd": ["int32", [2, 3], [0, 1, 2, 3, 4, 5]]}
    assert same(roundtrip(big), big)
    assert same(roundtrip(small, binary=True), small)
    frame = np.random.default_rng(0).integers(0, 256, size=(5, 7, 3), dtype=np.uint8)
    encoded = codec.encode_value(frame, binary=True)
    assert encoded["$b64"][:2] == ["|u1", [5, 7, 3]]
    back = roundtrip(frame, binary=True)
    assert same(back, frame) and back.flags.writeable


def test_plain_json_values_are_unchanged():
    value = {"a": [1, 2.5, "s", None, True], "b": {"c": {}}}
    assert codec.encode_value(value) == value
    assert codec.dumps(value) == b'{"a":[1,2.5,"s",null,true],"b":{"c":{}}}'


def test_unknown_objects_are_sent_as_their_repr():
    class Odd:
        def __repr__(self):
            return "<odd>"

    assert roundtrip({"x": Odd()}) == {"x": "<odd>"}


def test_object_and_complex_arrays_are_refused():
    with pytest.raises(codec.CodecError, match=r"cannot send a numpy array of dtype complex128"):
        codec.encode_value(np.zeros(2, dtype=complex))
    with pytest.raises(codec.CodecError, match=r"cannot send a numpy array of dtype object"):
        codec.encode_value(np.array([None, 1], dtype=object))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (b'{"x":NaN}', "NaN is not valid JSON"),
        (b'{"x":', "not valid JSON: Expecting value at line 1 column 6"),
        (b"\xff\xfe", "not UTF-8: invalid start byte at byte 0"),
        (b'{"$nd":["object",[1],[1]]}', "dtype 'object' is not allowed (only bool, int, uint, float)"),
        (b'{"$nd":["float32",[3],[1,2]]}', "$nd: 2 elements do not fill shape [3]"),
        (b'{"$nd":["float32",[-1],[]]}', "shape must be a list of non-negative ints, got [-1]"),
        (b'{"$nd":["int8",[1],["a"]]}', "$nd: element 'a' is not a number"),
        (b'{"$nd":["uint8",[1],[300]]}', "$nd: Python integer 300 out of bounds for uint8"),
        (b'{"$b64":["<f4",[2],"AAAA"]}', "$b64: 3 bytes do not fill shape [2] of float32"),
        (b'{"$b64":["<f4",[1],"!!"]}', "$b64: invalid base64"),
        (b'{"$np":["nonsense",1]}', "unknown dtype 'nonsense'"),
        (b'{"$f":"big"}', "$f must be 'nan', 'inf' or '-inf', got 'big'"),
        (b'{"$dict":[[[1],2]]}', "$dict: unhashable key [1]"),
        (b'{"$what":1}', "unknown tag '$what'"),
        (b"[" * 100000, "JSON nested too deeply"),
    ],
)
def test_malformed_json_and_tags_raise_codec_error(text, message):
    with pytest.raises(codec.CodecError) as caught:
        codec.loads(text)
    assert str(caught.value) == message


# --------------------------------------------------------------------------- spaces


ALL_SPACES = [
    spaces.Discrete(7),
    spaces.Discrete(3, start=-1),
    spaces.Box(-np.inf, np.inf, shape=(4,), dtype=np.float32),
    spaces.Box(low=np.array([-4.8, -np.inf], dtype=np.float32), high=np.array([4.8, np.inf], dtype=np.float32)),
    spaces.Box(0, 255, shape=(2, 3, 3), dtype=np.uint8),
    spaces.Box(-1.0, 1.0, shape=(), dtype=np.float64),
    spaces.MultiDiscrete([3, 4, 5]),
    spaces.MultiDiscrete(np.array([[2, 3], [4, 5]]), dtype=np.int32, start=np.array([[1, 0], [0, -2]])),
    spaces.MultiBinary(5),
    spaces.MultiBinary([2, 3]),
    spaces.Tuple((spaces.Discrete(2), spaces.Box(0, 1, shape=(1,)))),
    spaces.Dict({"b": spaces.Discrete(2), "a": spaces.Tuple((spaces.MultiBinary(2), spaces.Discrete(4)))}),
]


@pytest.mark.parametrize("space", ALL_SPACES, ids=[type(s).__name__ for s in ALL_SPACES])
def test_spaces_round_trip(space):
    back = codec.decode_space(codec.loads(codec.dumps(codec.encode_space(space))))
    assert back == space
    assert type(back) is type(space)
    if isinstance(space, spaces.Box):
        assert back.dtype == space.dtype
        assert back.low.tobytes() == space.low.tobytes() and back.high.tobytes() == space.high.tobytes()
    if isinstance(space, spaces.Dict):
        assert list(back.spaces) == list(space.spaces)
    space.seed(5)
    sample = space.sample()
    assert back.contains(roundtrip(sample))


def test_unsupported_space_is_refused_with_its_name():
    with pytest.raises(codec.CodecError) as caught:
        codec.encode_space(spaces.Text(5))
    assert str(caught.value) == (
        "the remote protocol does not support Text(1, 5, charset=0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz) "
        "(only Discrete, Box, MultiDiscrete, MultiBinary, Tuple, Dict)"
    )


def test_bad_space_descriptions_raise_codec_error():
    with pytest.raises(codec.CodecError, match=r"^unknown space type 'Graph'$"):
        codec.decode_space({"space": "Graph"})
    with pytest.raises(codec.CodecError, match=r"^bad Discrete space description: KeyError: 'n'$"):
        codec.decode_space({"space": "Discrete"})


# --------------------------------------------------------------------------- frames and addresses


@pytest.fixture
def socket_pair():
    a, b = socket.socketpair()
    a.settimeout(5)
    b.settimeout(5)
    yield a, b
    a.close()
    b.close()


def test_frames_split_and_coalesced_are_read_whole(socket_pair):
    a, b = socket_pair
    reader = FrameReader(b, max_bytes=1000)
    frames = encode_frame({"type": "ping"}) + encode_frame({"type": "step", "action": 1})
    a.sendall(frames[:3])
    a.sendall(frames[3:10])
    a.sendall(frames[10:])
    assert reader.read_message() == {"type": "ping"}
    assert reader.read_message() == {"type": "step", "action": 1}
    assert not reader.pending()


def test_frame_reader_reports_oversized_frames_and_closed_connections(socket_pair):
    a, b = socket_pair
    reader = FrameReader(b, max_bytes=10)
    a.sendall(struct.pack(">I", 11))
    with pytest.raises(FrameTooLarge, match=r"^frame of 11 bytes exceeds the limit of 10 bytes$"):
        reader.read_payload()
    a2, b2 = socket.socketpair()
    b2.settimeout(5)
    a2.sendall(struct.pack(">I", 5) + b"ab")
    a2.close()
    with pytest.raises(ConnectionClosed) as caught:
        FrameReader(b2, max_bytes=10).read_payload()
    assert caught.value.partial
    b2.close()


def test_frame_reader_gives_up_on_a_trickling_frame(socket_pair):
    a, b = socket_pair
    reader = FrameReader(b, max_bytes=100, frame_timeout=0.0)  # the frame deadline has passed at once
    a.sendall(struct.pack(">I", 5) + b"a")
    a.sendall(b"b")
    with pytest.raises(FrameTimeout, match=r"^frame not completed within 0 s$"):
        reader.read_payload()


@pytest.mark.parametrize(
    ("address", "expected"),
    [("127.0.0.1:5780", ("127.0.0.1", 5780)), ("[::1]:80", ("::1", 80)), (("localhost", 9), ("localhost", 9))],
)
def test_parse_address(address, expected):
    assert parse_address(address) == expected


@pytest.mark.parametrize(
    ("address", "message"),
    [
        ("5780", "address must be 'host:port' or (host, port), got '5780'"),
        ("host:http", "address 'host:http': port 'http' is not an integer"),
        ("host:0", "address 'host:0': port 0 is not in 1..65535"),
        (("host", "80"), "address must be 'host:port' or (host, port), got ('host', '80')"),
    ],
)
def test_parse_address_errors(address, message):
    with pytest.raises(ValueError) as caught:
        parse_address(address)
    assert str(caught.value) == message
