"""Issue 17 item 11: a damaged model file is one line naming it, never a traceback far from the
file (an IndexError in policy.act, SB3's AssertionError) nor NumPy's advice to allow pickle.
Every member of a saved agent, of both world-model kinds, is deleted, cut short, reshaped and fed
NaN, infinity and out-of-range integers."""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from icarus import Icarus
from icarus.save_file import read_agent_file
from lab.cli import main

ROOT = Path(__file__).resolve().parents[2]


def _saved(folder: Path, model: str) -> tuple[Path, dict, dict]:
    env = gym.make("FrozenLake-v1", is_slippery=True)
    path = folder / f"{model}.npz"
    Icarus(env, model=model, seed=21).learn(1500).save(path)
    header, arrays = read_agent_file(path)
    return path, header, arrays


def _mutations(arrays: dict[str, np.ndarray]):
    """(label, arrays) pairs, each a save that no agent writes."""
    for key, value in arrays.items():
        if key == "last_obs":  # the env's observation: its values are the env's business
            continue
        yield f"{key} deleted", {k: v for k, v in arrays.items() if k != key}
        if value.size == 0:
            continue
        bad_values = (
            [np.nan, np.inf, -np.inf] if value.dtype.kind == "f" else [-1, 10**9] if value.dtype.kind in "iu" else []
        )
        for bad in bad_values:
            if key in ("model.count", "model.outcome_counts") and bad == 10**9:
                continue  # a large count is a count
            changed = value.copy()
            changed.flat[-1] = bad
            yield f"{key}[-1] = {bad}", {**arrays, key: changed}
        yield f"{key} one short", {**arrays, key: value[:-1]}
        yield f"{key} reshaped", {**arrays, key: value.reshape(-1, 1) if value.ndim == 1 else value.reshape(-1)}
        yield f"{key} complex", {**arrays, key: value.astype(np.complex128)}


@pytest.fixture(scope="module")
def saves(tmp_path_factory):
    folder = tmp_path_factory.mktemp("saves")
    return {model: _saved(folder, model) for model in ("deterministic", "counts")}


def test_every_damaged_member_is_one_value_error_naming_the_file(saves, tmp_path):
    env = gym.make("FrozenLake-v1", is_slippery=True)
    tried = 0
    for model, (_, header, arrays) in saves.items():
        for label, damaged in _mutations(arrays):
            if model == "deterministic" and label == "model.count deleted":
                continue  # files from before the model counted tries: one try per tried pair
            path = tmp_path / "damaged.npz"
            np.savez(path, header=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8), **damaged)
            with pytest.raises(ValueError) as caught:
                Icarus.load(path, env=env)
            message = str(caught.value)
            assert message.startswith(f"{path}: ") and "\n" not in message, (model, label, message)
            tried += 1
    assert tried == 126  # 122 before the deterministic model kept its tries (model.count)


def test_a_pickled_member_is_not_a_save_without_numpy_advice(saves, tmp_path):
    path = saves["deterministic"][0]
    pickled = tmp_path / "pickled.npz"
    with zipfile.ZipFile(path) as source, zipfile.ZipFile(pickled, "w") as target:
        for info in source.infolist():
            if info.filename != "q.npy":
                target.writestr(info, source.read(info))
        buffer = io.BytesIO()
        np.save(buffer, np.array([{"q": 1}], dtype=object), allow_pickle=True)
        target.writestr("q.npy", buffer.getvalue())
    with pytest.raises(ValueError) as caught:
        Icarus.load(pickled)
    assert str(caught.value) == (
        f"{pickled}: not a readable Icarus save file (truncated or corrupt?): it holds pickled Python objects, "
        "which an Icarus save never does"
    )
    assert "allow_pickle" not in str(caught.value)


@pytest.fixture(scope="module")
def icarus_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("run") / "run"
    code = main(["train", str(ROOT / "configs" / "accel.yaml"), "--set", f"output.folder={folder}",
                 "--set", "budget.laps=1", "--set", "output.plot=false"])  # fmt: skip
    assert code == 0
    return folder


def test_an_icarus_model_with_a_dqn_experiment_file_is_one_line(icarus_run, capsys):
    model = icarus_run / "model.npz"
    assert main(["evaluate", str(model), "--config", str(ROOT / "configs" / "dqn_accel.yaml")]) == 2
    assert capsys.readouterr().err == (
        f"icarus: error: cannot load {model}: a dqn model is a .zip file; is the experiment file the one this "
        "model was trained with?\n"
    )


def test_a_foreign_zip_as_a_dqn_model_is_one_line(icarus_run, capsys, tmp_path):
    foreign = tmp_path / "model.zip"
    with zipfile.ZipFile(foreign, "w") as archive:
        archive.writestr("notes.txt", "not a model")
    assert main(["evaluate", str(foreign), "--config", str(ROOT / "configs" / "dqn_accel.yaml")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"icarus: error: cannot load {foreign}: not a valid dqn save (") and err.count("\n") == 1


def test_a_nan_q_table_through_the_cli_is_one_line(icarus_run, capsys, tmp_path):
    header, arrays = read_agent_file(icarus_run / "model.npz")
    arrays["q"][3, 2] = np.nan
    damaged = tmp_path / "model.npz"
    np.savez(damaged, header=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8), **arrays)
    assert main(["evaluate", str(damaged), "--config", str(icarus_run / "config.yaml"), "--out",
                 str(tmp_path / "out.json")]) == 2  # fmt: skip
    assert capsys.readouterr().err == (
        f"icarus: error: cannot load {damaged}: {damaged}: invalid Icarus save file: member 'q' holds values that "
        "are not finite numbers\n"
    )
    assert not (tmp_path / "out.json").exists()
