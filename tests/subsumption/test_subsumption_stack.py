"""The stack as an agent: determinism, save/load as one file, refused bad files."""

import json
import zipfile

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from subsumption.stack import SubsumptionStack
from subsumption.stack_file import FORMAT


def make_env():
    return gym.make("pharos-multilane-v0")


class Actions:
    """Callable callback recording every executed action."""

    def __init__(self):
        self.actions = []

    def __call__(self, local_vars, _globals):
        self.actions.append(int(local_vars["actions"][0]))
        return True


def learned(steps, seed, *, stack=None, env=None):
    env = env or make_env()
    stack = stack or SubsumptionStack(env, {}, seed=seed)
    record = Actions()
    stack.learn(steps, callback=record, reset_num_timesteps=False)
    return stack, record.actions


def tables(stack):
    return [m.learner.q_table.to_array() for m in stack.modules]


def test_same_seed_same_trajectory_and_tables_different_seed_different_trajectory():
    a, actions_a = learned(1500, seed=4)
    b, actions_b = learned(1500, seed=4)
    _, actions_c = learned(1500, seed=5)
    assert actions_a == actions_b
    for qa, qb in zip(tables(a), tables(b)):
        np.testing.assert_array_equal(qa, qb)
    assert actions_a != actions_c
    # The module seeds are spawned from the one seed.
    assert a.module_seeds == b.module_seeds and len(set(a.module_seeds)) == 2


def test_save_then_load_continues_exactly_as_if_never_saved(tmp_path):
    straight, actions_straight = learned(1200, seed=2)

    env = make_env()
    first, actions_first = learned(700, seed=2, env=env)
    path = tmp_path / "stack.zip"
    first.save(path)
    resumed = SubsumptionStack.load(path, env=first.get_env(), force_reset=False)  # the VecEnv it ran on
    assert resumed.num_timesteps == 700 and resumed.wins == first.wins
    _, actions_rest = learned(500, seed=2, stack=resumed)
    assert actions_first + actions_rest == actions_straight
    for qa, qb in zip(tables(resumed), tables(straight)):
        np.testing.assert_array_equal(qa, qb)
    assert resumed.wins == straight.wins and resumed.suppressions == straight.suppressions


def test_loaded_stack_without_an_env_predicts_as_the_saved_one(tmp_path):
    stack, _ = learned(1500, seed=0)
    path = tmp_path / "stack.zip"
    stack.save(path)
    with zipfile.ZipFile(path) as archive:
        header = json.loads(archive.read("header.json"))
        assert header["format"] == FORMAT and header["version"] == 1
        assert sorted(archive.namelist()) == ["header.json", "layers/acceleration.npz", "layers/lane_change.npz"]
    loaded = SubsumptionStack.load(path)
    assert loaded.get_env() is None
    rng = np.random.default_rng(0)
    space = make_env().observation_space
    batch = rng.uniform(space.low, space.high, size=(300, len(space.low))).astype(np.float32)
    for deterministic in (True, False):  # the predict generators were saved too
        a, _ = stack.predict(batch, deterministic=deterministic)
        b, _ = loaded.predict(batch, deterministic=deterministic)
        np.testing.assert_array_equal(a, b)
        assert len(set(a.tolist())) > 3  # learned commands, not one default
    for qa, qb in zip(tables(loaded), tables(stack)):
        np.testing.assert_array_equal(qa, qb)


def test_truncated_foreign_and_mismatched_files_are_refused_naming_the_file(tmp_path):
    stack, _ = learned(200, seed=0)
    path = tmp_path / "stack.zip"
    stack.save(path)
    data = path.read_bytes()
    truncated = tmp_path / "truncated.zip"
    truncated.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match=rf"{truncated}: not a readable subsumption stack file \(truncated"):
        SubsumptionStack.load(truncated)
    icarus_file = tmp_path / "icarus.npz"
    stack.modules[0].learner.save(icarus_file)
    with pytest.raises(ValueError, match=rf"{icarus_file}: not a subsumption stack file"):
        SubsumptionStack.load(icarus_file)
    with pytest.raises(ValueError, match="does not match the one the stack was built for"):
        SubsumptionStack.load(path, env=gym.make("pharos-multilane-v0", config={"lanes_count": 2}))
