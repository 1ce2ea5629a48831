"""Loading SB3 DQN/PPO zips without unpickling anything.

SB3's ``load`` rebuilds every ``":serialized:"`` entry of the zip's ``data`` member with
cloudpickle, so a crafted zip runs code as it loads. Here the zip is read first: the serialized
entries must be exactly the ones this code's DQN/PPO save (:data:`SERIALIZED_DQN`,
:data:`SERIALIZED_PPO`), and each is supplied through SB3's ``custom_objects``, built from the
experiment's agent config and the env, so that SB3 never reaches cloudpickle. The readable
description SB3 writes beside each pickle (type, spaces' shape and bounds, schedule values) must
match the supplied object's, so a model of another config or env is refused, not silently
reinterpreted. The weights (``*.pth``) are read by SB3 with ``torch.load(weights_only=True)``,
which loads tensors only. See docs/security.md.
"""

from __future__ import annotations

import io
import json
import os
import zipfile
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

from icarus_common import model_files
from icarus_common.errors import UserError

#: the ``data`` entries SB3 pickles in the zips of this code's DQN and PPO
SERIALIZED_DQN = frozenset(
    {"policy_class", "policy_kwargs", "observation_space", "action_space", "replay_buffer_class",
     "train_freq", "lr_schedule", "exploration_schedule"}
)  # fmt: skip
SERIALIZED_PPO = frozenset(
    {"policy_class", "policy_kwargs", "observation_space", "action_space", "rollout_buffer_class",
     "clip_range", "lr_schedule"}
)  # fmt: skip
#: run state SB3 pickles once a model has trained, and the type of each: SB3 resets the last
#: observation and episode starts of a model loaded with an env, and the episode-statistics
#: buffers only feed SB3's logger (not configured here), so they are supplied empty
RUN_STATE_TYPES = {
    "_last_obs": "<class 'numpy.ndarray'>",
    "_last_original_obs": "<class 'numpy.ndarray'>",
    "_last_episode_starts": "<class 'numpy.ndarray'>",
    "ep_info_buffer": "<class 'collections.deque'>",
    "ep_success_buffer": "<class 'collections.deque'>",
}
#: largest zip, and ``*.pth`` member, read [bytes]: far above any MLP an experiment file can ask for
MAX_ZIP_BYTES = 2**31
#: description fields that differ between two equal objects (a seeded RNG, memory addresses)
_UNSTABLE_FIELDS = frozenset({"_np_random"})


def read_zip(path: Path) -> bytes:
    """The file's bytes (at most :data:`MAX_ZIP_BYTES`): checked and then loaded from memory, so
    that SB3 reads exactly the bytes that were checked."""
    name = os.fspath(path)
    model_files.check_regular_file(name)
    size = os.path.getsize(name)
    if size > MAX_ZIP_BYTES:
        raise ValueError(f"{size:,} bytes, more than the {MAX_ZIP_BYTES:,} of any model this code saves")
    with open(name, "rb") as handle:
        return handle.read(MAX_ZIP_BYTES + 1)


def read_data(path: Path | bytes) -> dict[str, Any]:
    """The zip's ``data`` member as JSON, bounded; ``ValueError`` for anything that is not an SB3 zip."""
    raw = path if isinstance(path, bytes) else read_zip(path)
    with zipfile.ZipFile(io.BytesIO(raw)) as archive:
        for info in archive.infolist():
            if info.filename.endswith(".pth") and info.file_size > MAX_ZIP_BYTES:
                raise ValueError(f"member {info.filename!r} declares {info.file_size:,} bytes")
        if "data" not in archive.namelist():
            raise ValueError("not an SB3 model zip (no 'data' member)")
        text = model_files.read_member(archive, "data", model_files.MAX_HEADER_BYTES)
    data = model_files.parse_json(text, what="data")
    if not isinstance(data, dict):
        raise ValueError("not an SB3 model zip ('data' is not a JSON object)")
    return data


def policy_kwargs_from_data(data: dict[str, Any]) -> dict[str, Any]:
    """The experiment-file form of the zip's ``policy_kwargs`` (``net_arch``, ``activation_fn`` name),
    read from SB3's description of it; ``ValueError`` for anything an experiment file cannot set."""
    from baselines.dqn_config import ACTIVATIONS, PolicyKwargs

    described = data.get("policy_kwargs")
    if not isinstance(described, dict):
        raise ValueError("its data has no 'policy_kwargs' entry")
    names = {str(PolicyKwargs(activation_fn=name).to_sb3()["activation_fn"]): name for name in ACTIVATIONS}
    activation = described.get("activation_fn", str(PolicyKwargs().to_sb3()["activation_fn"]))
    if activation not in names:
        allowed = ", ".join(ACTIVATIONS)
        raise ValueError(f"its policy_kwargs.activation_fn {_short_repr(activation)} is none of {allowed}")
    return {"net_arch": described.get("net_arch"), "activation_fn": names[activation]}


def schedule_value(data: dict[str, Any], key: str) -> float:
    """The constant of a ``FloatSchedule(ConstantSchedule(val=x))`` entry, read from its description."""
    import re

    described = data.get(key)
    text = described.get("value_schedule") if isinstance(described, dict) else None
    match = re.fullmatch(r"ConstantSchedule\(val=([-+0-9.eE]+)\)", text) if isinstance(text, str) else None
    if match is None:
        raise ValueError(f"its {key!r} is not a constant schedule")
    return float(match.group(1))


def spaces_from_data(data: dict[str, Any]) -> tuple[Any, Any]:
    """``(observation_space, action_space)`` rebuilt from SB3's descriptions (a ``Box`` and a ``Discrete``)."""
    import numpy as np
    from gymnasium import spaces

    observation, action = data.get("observation_space"), data.get("action_space")
    box, discrete = "<class 'gymnasium.spaces.box.Box'>", "<class 'gymnasium.spaces.discrete.Discrete'>"
    if not (isinstance(observation, dict) and observation.get(":type:") == box):
        raise ValueError("its observation space is not a Box; pass the env it runs on")
    if not (isinstance(action, dict) and action.get(":type:") == discrete):
        raise ValueError("its action space is not a Discrete; pass the env it runs on")
    try:
        shape, dtype = tuple(int(n) for n in observation["_shape"]), np.dtype(observation["dtype"])
        bounds = [_array(observation[key], shape, dtype) for key in ("low", "high")]
        box_space = spaces.Box(*bounds, shape=shape, dtype=dtype)
        return box_space, spaces.Discrete(int(action["n"]), start=int(action["start"]))
    except (KeyError, TypeError, ValueError) as error:
        raise ValueError(f"its spaces cannot be read without the env ({_short_repr(error)}); pass the env") from None


def _array(text: Any, shape: tuple[int, ...], dtype: Any) -> Any:
    import numpy as np

    if not isinstance(text, str) or "..." in text:
        raise ValueError("bounds not written out in full")
    values = [float(token) for token in text.replace("[", " ").replace("]", " ").split()]
    return np.array(values, dtype=dtype).reshape(shape)


def _description(value: Any) -> dict[str, Any]:
    """SB3's readable description of a pickled ``value`` (its ``data_to_json`` entry less the pickle)."""
    from stable_baselines3.common.save_util import data_to_json

    entry = json.loads(data_to_json({"value": value}))["value"]
    if isinstance(value, type):  # a class: its name and module (its docstrings change between versions)
        return {":type:": entry[":type:"], "__module__": entry.get("__module__")}
    return {key: item for key, item in entry.items() if key != ":serialized:"}


def _stable(description: dict[str, Any]) -> dict[str, Any]:
    return {
        key: item
        for key, item in description.items()
        if key not in _UNSTABLE_FIELDS and not (isinstance(item, str) and " at 0x" in item)
    }


def run_state(data: dict[str, Any]) -> dict[str, Any]:
    """Replacements of :data:`RUN_STATE_TYPES`' entries (see there), refused when pickled as another type."""
    for key, kind in RUN_STATE_TYPES.items():
        item = data.get(key)
        if isinstance(item, dict) and ":serialized:" in item and item.get(":type:") != kind:
            raise ValueError(f"its {key!r} is a pickled {item.get(':type:')}, not the {kind} SB3 saves there")
    window = data.get("_stats_window_size", 100)
    if type(window) is not int or not 0 < window <= 10**6:
        raise ValueError(f"its '_stats_window_size' is {_short_repr(window)}, not a positive integer")
    buffers = {"ep_info_buffer": deque(maxlen=window), "ep_success_buffer": deque(maxlen=window)}
    return {"_last_obs": None, "_last_original_obs": None, "_last_episode_starts": None, **buffers}


def _short_repr(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def check_entries(data: dict[str, Any], expected: dict[str, Any], algorithm: str) -> None:
    """``ValueError`` unless ``data``'s pickled entries are exactly ``expected``'s keys (plus run state
    of the right type), each described alike."""
    pickled = {key for key, item in data.items() if isinstance(item, dict) and ":serialized:" in item}
    unexpected = sorted(pickled - set(expected) - set(RUN_STATE_TYPES))
    if unexpected:
        raise ValueError(
            f"entry {unexpected[0]!r} holds a pickled Python object that no {algorithm} model of this code "
            "saves; pickles can run code, so the file is not loaded (docs/security.md)"
        )
    missing = sorted(set(expected) - pickled)
    if missing:
        raise ValueError(f"not a {algorithm} model of this code: its data lacks the entries {', '.join(missing)}")
    for key, value in expected.items():
        saved = {k: v for k, v in data[key].items() if k != ":serialized:"}
        if isinstance(value, type):
            saved = {":type:": saved.get(":type:"), "__module__": saved.get("__module__")}
        _compare(key, _stable(saved), _stable(_description(value)))


def _compare(key: str, saved: dict[str, Any], expected: dict[str, Any]) -> None:
    """``ValueError`` naming the fields of entry ``key`` where the file's description and the experiment's differ."""
    fields = [field for field in {**expected, **saved} if saved.get(field) != expected.get(field)]
    if fields:
        raise ValueError(
            f"its {key!r} has {_fields(saved, fields)}, the experiment's has {_fields(expected, fields)}; "
            "is the experiment file the one this model was trained with?"
        )


def _fields(description: dict[str, Any], fields: list[str], limit: int = 120) -> str:
    text = ", ".join(f"{field}={description.get(field)}" for field in fields)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def load(cls: type, path: Path, env: Any, entries: Callable[[dict[str, Any], Any], dict[str, Any]]) -> Any:
    """``cls.load(path, env)`` with every pickled entry supplied (see the module docstring).

    :param cls: ``stable_baselines3.DQN`` or ``PPO``
    :param env: the env the model runs on, or None to rebuild the spaces from the zip's descriptions
    :param entries: ``(data, env) -> objects`` of the entries SB3 pickles, as the experiment's
        config builds them for an env with ``env``'s spaces
    """
    algorithm = cls.__name__
    try:
        raw = read_zip(path)
        data = read_data(raw)
        _check_keys(data, cls)
        space_env = env if env is not None else _SpacesOnly(*spaces_from_data(data))
        expected = entries(data, space_env)
        check_entries(data, expected, algorithm)
        supplied = {**run_state(data), **expected}
        return cls.load(io.BytesIO(raw), env=env, device="cpu", custom_objects=supplied)
    except (ValueError, KeyError, OSError, EOFError, RuntimeError, zipfile.BadZipFile) as error:
        raise UserError(f"{path}: cannot load as a {algorithm} model: {_one_line(error)}") from None
    except (AssertionError, TypeError, IndexError, AttributeError) as error:  # SB3 on a foreign zip
        raise UserError(f"{path}: not a valid {algorithm} save ({_one_line(error)})") from None


def _check_keys(data: dict[str, Any], cls: type) -> None:
    """``ValueError`` for a ``data`` key that SB3's ``model.__dict__.update(data)`` would turn into
    a replacement of a method or property of ``cls`` (a file can hold any plain JSON keys)."""
    for key in data:
        attribute = getattr(cls, key, None)
        if key.startswith("__") or callable(attribute) or isinstance(attribute, property):
            raise ValueError(
                f"its data entry {_short_repr(key)} would replace the {cls.__name__} attribute of that name"
            )


class _SpacesOnly:
    """What :func:`load`'s ``entries`` read of an env: its two spaces."""

    def __init__(self, observation_space: Any, action_space: Any) -> None:
        self.observation_space = observation_space
        self.action_space = action_space


def _one_line(error: BaseException) -> str:
    text = " ".join(str(error).split())
    return text if len(text) <= 500 else text[:497] + "..."
