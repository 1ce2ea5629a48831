"""Every model-file loader x {deep nesting, a huge declared size, random bytes, a truncated file, an
empty file, a directory, a device}: one error line naming the file, raised before anything large is read or
allocated (the size checks name the declared size, which only a check of the header can know).

Loaders: the Icarus ``.npz`` (icarus/save_file.py), the rule-based ``.json``
(baselines/rule_based.py), the subsumption stack ``.zip`` (subsumption/stack_file.py), SB3 DQN
and PPO ``.zip`` (baselines/sb3_zip.py); the remote protocol's frames (pharos_remote/codec.py,
which has no files: its payloads get the same inputs).
"""

from __future__ import annotations

import io
import struct
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from icarus_common.errors import UserError

ROOT = Path(__file__).resolve().parents[2]
DEEP = b"[" * 100_000 + b"]" * 100_000
HUGE = 10**13  # elements: 72.8 TiB of float64
RANDOM = np.random.default_rng(2024).bytes(4096)


def _npy_header(shape: tuple[int, ...]) -> bytes:
    buffer = io.BytesIO()
    np.lib.format.write_array_header_1_0(buffer, {"descr": "<f8", "fortran_order": False, "shape": shape})
    return buffer.getvalue()


def _declaring(path: Path, member: str, size: int) -> None:
    """Rewrite ``member``'s uncompressed size in ``path``'s central directory to ``size`` (< 4 GiB)."""
    data = bytearray(path.read_bytes())
    name = member.encode()
    at = data.rfind(b"PK\x01\x02")
    while at != -1:
        name_length = struct.unpack_from("<H", data, at + 28)[0]
        if bytes(data[at + 46 : at + 46 + name_length]) == name:
            struct.pack_into("<I", data, at + 24, size)
            path.write_bytes(bytes(data))
            return
        at = data.rfind(b"PK\x01\x02", 0, at)
    raise AssertionError(f"no central directory entry for {member}")


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    """kind -> (a valid saved model, load(path) -> agent)."""
    from baselines import dqn, ppo
    from baselines.rule_based import RuleBasedDriver
    from icarus import Icarus
    from lab.run.experiment import load_experiment_config
    from subsumption.stack import SubsumptionStack

    folder = tmp_path_factory.mktemp("models")
    icarus_path = folder / "icarus.npz"
    Icarus(gym.make("FrozenLake-v1"), seed=1).learn(50).save(icarus_path)
    saved = {"icarus": (icarus_path, lambda path: Icarus.load(path))}
    for kind, name, suffix in (("rule_based", "rule_based_accel", ".json"), ("stack", "multilane_subsumption", ".zip"),
                               ("dqn", "dqn_accel", ".zip"), ("ppo", "ppo_accel", ".zip")):  # fmt: skip
        config = load_experiment_config(ROOT / "configs" / f"{name}.yaml")
        env = config.make_env()
        path = folder / f"{kind}{suffix}"
        config.algorithm.build(config.agent_config, env, 1).save(path)
        load = {
            "rule_based": lambda path: RuleBasedDriver.load(path, None),
            "stack": lambda path: SubsumptionStack.load(path),
            "dqn": lambda path, env=env, c=config: dqn.load(path, env, c.agent_config),
            "ppo": lambda path, env=env, c=config: ppo.load(path, env, c.agent_config),
        }[kind]
        saved[kind] = (path, load)
    return saved


def _zip_with(path: Path, members: dict[str, bytes]) -> None:
    with zipfile.ZipFile(path, "w") as archive:
        for name, content in members.items():
            archive.writestr(name, content)


def _deep(kind: str, valid: Path, path: Path) -> None:
    if kind == "icarus":
        np.savez(path, header=np.frombuffer(DEEP, dtype=np.uint8))
    elif kind == "rule_based":
        path.write_bytes(DEEP)
    else:
        _zip_with(path, {"header.json" if kind == "stack" else "data": DEEP})


def _huge(kind: str, valid: Path, path: Path) -> None:
    """A member (or, for the JSON file, the file itself) larger than any loader may read."""
    if kind == "icarus":
        with zipfile.ZipFile(valid) as source, zipfile.ZipFile(path, "w") as target:
            for info in source.infolist():
                content = source.read(info)
                target.writestr(info, _npy_header((HUGE,)) + b"\x00" * 8 if info.filename == "q.npy" else content)
    elif kind == "rule_based":
        with open(path, "wb") as handle:  # sparse: no disk used
            handle.truncate(2**34)
    else:
        path.write_bytes(valid.read_bytes())
        _declaring(path, "header.json" if kind == "stack" else "data", 2**32 - 1)


MAKERS = {
    "deep nesting": _deep,
    "huge declared size": _huge,
    "random bytes": lambda kind, valid, path: path.write_bytes(RANDOM),
    "truncated": lambda kind, valid, path: path.write_bytes(valid.read_bytes()[: valid.stat().st_size // 2]),
    "empty": lambda kind, valid, path: path.write_bytes(b""),
    "directory": lambda kind, valid, path: path.mkdir(),
    "a device": lambda kind, valid, path: path.symlink_to("/dev/zero"),  # endless bytes: never read
}
KINDS = ("icarus", "rule_based", "stack", "dqn", "ppo")
#: what the one line says, beyond the file's name, where it is specific to the input
EXPECTED = {
    "deep nesting": "nested more than 100 deep",
    "huge declared size": {
        "icarus": "member 'q': declares shape (10000000000000,) (80,000,000,000,000 bytes) but holds 136 bytes",
        "rule_based": "17,179,869,184 bytes, more than a driver file holds",
        "stack": "member 'header.json' declares 4,294,967,295 bytes, more than the 16,777,216 allowed",
        "dqn": "member 'data' declares 4,294,967,295 bytes, more than the 16,777,216 allowed",
        "ppo": "member 'data' declares 4,294,967,295 bytes, more than the 16,777,216 allowed",
    },
    "empty": "the file is empty",
    "directory": "it is a directory, not a file",
    "a device": "it is not a regular file",
}


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("damage", sorted(MAKERS))
def test_every_loader_refuses_every_damaged_file_in_one_line(models, tmp_path, kind, damage):
    valid, load = models[kind]
    path = tmp_path / f"damaged{valid.suffix}"
    MAKERS[damage](kind, valid, path)
    with pytest.raises((ValueError, UserError)) as caught:
        load(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: ") and "\n" not in message and len(message) < 600, message
    assert "Traceback" not in message and "allow_pickle" not in message and "pickled" not in message
    expected = EXPECTED.get(damage)
    if isinstance(expected, dict):
        expected = expected[kind]
    if expected is not None:
        assert expected in message, message


def test_the_class_covers_five_loaders_by_seven_inputs():
    assert len(KINDS) * len(MAKERS) == 35  # the count the closing table reports


# --------------------------------------------------------------------------- remote frames

FRAME_INPUTS = {
    "deep nesting": (DEEP, "JSON nested too deeply"),
    "huge declared shape ($nd)": (
        b'{"$nd": ["float64", [10000000000000], []]}',
        "$nd: 0 elements do not fill shape [10000000000000]",
    ),
    "huge declared shape ($b64)": (
        b'{"$b64": ["<f8", [10000000000000], ""]}',
        "$b64: 0 bytes do not fill shape [10000000000000] of float64",
    ),
    "random bytes": (RANDOM, "not UTF-8"),
    "truncated": (b'{"type": "step", "action": [1, 2', "not valid JSON"),
    "empty": (b"", "not valid JSON"),
}


@pytest.mark.parametrize("label", sorted(FRAME_INPUTS))
def test_every_damaged_frame_payload_is_one_codec_error(label):
    from pharos_remote import codec

    payload, expected = FRAME_INPUTS[label]
    with pytest.raises(codec.CodecError) as caught:
        codec.loads(payload)
    assert str(caught.value).startswith(expected) and "\n" not in str(caught.value)


def test_a_frame_cut_short_is_a_closed_connection_mid_frame():
    import socket

    from pharos_remote.protocol import ConnectionClosed, FrameReader

    left, right = socket.socketpair()
    with left, right:
        left.sendall(struct.pack(">I", 100) + b'{"type"')
        left.shutdown(socket.SHUT_WR)
        with pytest.raises(ConnectionClosed) as caught:
            FrameReader(right, 1 << 20).read_message()
    assert caught.value.partial and str(caught.value) == "connection closed in the middle of a frame"


def test_read_npz_reads_what_numpy_writes(tmp_path):
    """The header-first reader returns NumPy's own arrays: values, dtypes, shapes, memory order."""
    from icarus_common.model_files import read_npz

    arrays = {
        "q": np.arange(12.0).reshape(3, 4),
        "fortran": np.asfortranarray(np.arange(6, dtype=np.int32).reshape(2, 3)),
        "empty": np.zeros((0, 3)),
        "flags": np.array([True, False]),
        "scalar": np.array(np.float32(2.5)),
        "big_endian": np.array([1, 2], dtype=">u2"),
    }
    np.savez(tmp_path / "a.npz", **arrays)
    read = read_npz(str(tmp_path / "a.npz"))
    assert sorted(read) == sorted(arrays)
    for key, array in arrays.items():
        assert read[key].dtype == array.dtype and read[key].shape == array.shape and np.array_equal(read[key], array)
    assert read["fortran"].flags.f_contiguous and read["q"].flags.writeable
