"""Save and load: one versioned file, atomic, refuses damage, resumes exactly."""

from __future__ import annotations

import json
import zipfile

import gymnasium as gym
import numpy as np
import pytest

from icarus import Icarus
from icarus.save_file import read_agent_file, write_agent_file


def trained(
    planning: str = "prioritized_sweeping", model: str = "deterministic", steps: int = 1500, **kwargs
) -> Icarus:
    env = gym.make("FrozenLake-v1", is_slippery=True)
    return Icarus(env, planning=planning, model=model, seed=21, **kwargs).learn(steps)


@pytest.mark.parametrize(
    ("planning", "model"),
    [("prioritized_sweeping", "deterministic"), ("prioritized_sweeping", "counts"), ("dyna", "counts")],
)
def test_round_trip_gives_identical_predictions_and_state(tmp_path, planning, model):
    agent = trained(planning, model, bias_from_past_experience=True)
    path = tmp_path / "agent.npz"
    agent.save(path)
    loaded = Icarus.load(path)
    np.testing.assert_array_equal(loaded.q_table.to_array(), agent.q_table.to_array())
    assert loaded.hyperparameters() == agent.hyperparameters()
    assert (loaded.num_timesteps, loaded.num_updates) == (agent.num_timesteps, agent.num_updates)
    states = np.arange(16)
    for deterministic in (True, False):
        a1, s1 = agent.predict(states, deterministic=deterministic)
        a2, s2 = loaded.predict(states, deterministic=deterministic)
        np.testing.assert_array_equal(a1, a2)
        np.testing.assert_array_equal(s1, s2)


def test_a_box_agent_keeps_its_discretizer(tmp_path):
    from test_icarus_agent import BoxEnv

    agent = Icarus(BoxEnv(), discretizer={"gap_ahead": [0, 10, 20, 90]}, seed=1).learn(40)
    agent.save(tmp_path / "box.npz")
    loaded = Icarus.load(tmp_path / "box.npz", env=BoxEnv())
    assert loaded.discretizer.to_spec() == {"gap_ahead": [0.0, 10.0, 20.0, 90.0]}
    obs = np.array([[0, 5], [0, 15], [0, 95]], dtype=np.float32)
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], agent.predict(obs, deterministic=True)[0])


@pytest.mark.parametrize("planning", ["prioritized_sweeping", "dyna"])
def test_save_load_learn_continues_exactly_as_without_saving(tmp_path, planning):
    straight = trained(planning, steps=1000, planning_limit=3)
    straight.learn(1000, reset_num_timesteps=False)

    env = gym.make("FrozenLake-v1", is_slippery=True)
    first = Icarus(env, planning=planning, seed=21, planning_limit=3).learn(1000)
    first.save(tmp_path / "checkpoint.npz")
    # To continue the saved episode, load onto the VecEnv it was running on (as with SB3).
    resumed = Icarus.load(tmp_path / "checkpoint.npz", env=first.get_env(), force_reset=False)
    resumed.learn(1000, reset_num_timesteps=False)

    np.testing.assert_array_equal(resumed.q_table.to_array(), straight.q_table.to_array())
    assert (resumed.num_timesteps, resumed.num_updates) == (straight.num_timesteps, straight.num_updates)


def test_a_truncated_file_is_refused_naming_it(tmp_path):
    path = tmp_path / "agent.npz"
    trained().save(path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match=rf"^{path}: not a readable Icarus save file \(truncated or corrupt\?\)"):
        Icarus.load(path)


def test_a_corrupted_member_is_refused(tmp_path):
    path = tmp_path / "agent.npz"
    trained().save(path)
    data = bytearray(path.read_bytes())
    with zipfile.ZipFile(path) as archive:
        info = archive.getinfo("q.npy")
    start = info.header_offset + 30 + len(info.filename) + 200  # inside the Q array's data
    data[start] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(ValueError, match=rf"^{path}: not a readable Icarus save file"):
        Icarus.load(path)


def test_a_wrong_version_or_foreign_file_is_refused(tmp_path):
    header, arrays = read_agent_file(_saved(tmp_path))
    newer = tmp_path / "newer.npz"
    np.savez(newer, header=np.frombuffer(json.dumps({**header, "version": 99}).encode(), dtype=np.uint8), **arrays)
    with pytest.raises(ValueError) as error:
        Icarus.load(newer)
    assert (
        str(error.value)
        == f"{newer}: Icarus save file version 99 cannot be read by this Icarus, which reads versions 1, 2"
    )
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, weights=np.zeros(3))
    with pytest.raises(ValueError, match=r"not an Icarus save file \(no 'header' member\)"):
        Icarus.load(foreign)
    text = tmp_path / "notes.txt"
    text.write_text("hello")
    with pytest.raises(ValueError, match=r"not a readable Icarus save file"):
        Icarus.load(text)


def test_an_incomplete_file_is_refused(tmp_path):
    header, arrays = read_agent_file(_saved(tmp_path))
    del arrays["model.pairs"]
    broken = tmp_path / "broken.npz"
    write_agent_file(broken, {k: v for k, v in header.items() if k not in ("format", "version")}, arrays)
    with pytest.raises(ValueError, match=rf"^{broken}: incomplete or inconsistent Icarus save file"):
        Icarus.load(broken)


def test_loading_onto_a_different_env_is_refused(tmp_path):
    path = _saved(tmp_path)
    with pytest.raises(ValueError, match="the environment does not match the one the agent was trained on"):
        Icarus.load(path, env=gym.make("FrozenLake-v1", map_name="8x8"))


def test_a_failed_save_leaves_the_previous_file(tmp_path, monkeypatch):
    path = _saved(tmp_path)
    before = path.read_bytes()
    agent = trained(steps=100)

    def explode(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez", explode)
    with pytest.raises(OSError, match="disk full"):
        agent.save(path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]


def test_the_file_holds_no_pickle(tmp_path):
    path = _saved(tmp_path)
    with np.load(path, allow_pickle=False) as npz:
        assert all(npz[name].dtype != object for name in npz.files)


def _saved(tmp_path):
    path = tmp_path / "agent.npz"
    trained(steps=300).save(path)
    return path
