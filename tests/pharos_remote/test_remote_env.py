"""RemoteEnv against ``icarus serve-env`` subprocesses: the remote env behaves as the local one."""

from __future__ import annotations

import sys
import threading
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_remote_support import TOY_ID, ServerProcess

from icarus.default_bins import TASK_FACTS
from icarus.interface import default_discretizer_of
from pharos_remote import (
    RemoteConnectionError,
    RemoteEnv,
    RemoteEnvCreationError,
    RemoteEnvException,
    ResetNeededError,
)

ACCEL_V0_BINS = {
    "speed": {"low": -1.25, "high": 121.25, "bins": 49},
    "gap_ahead": [0, 25, 50, 100, 200, 350, 499.9, 501],
}
"""pharos-accel-v0's default bins in Icarus (configs/accel.yaml's)."""

REMOTE_TEST_ID = "icarus-test-remote-v0"
if REMOTE_TEST_ID not in gym.registry:
    gym.register(REMOTE_TEST_ID, entry_point="pharos_remote.client:RemoteEnv")


def start(tmp_path_factory, *args):
    log = tmp_path_factory.mktemp("server") / "server.log"
    return ServerProcess(*args, log_path=log)


@pytest.fixture(scope="module")
def cartpole(tmp_path_factory):
    server = start(tmp_path_factory, "CartPole-v1")
    yield server
    server.kill()


@pytest.fixture(scope="module")
def toy(tmp_path_factory):
    server = start(tmp_path_factory, TOY_ID)
    yield server
    server.kill()


@pytest.fixture(scope="module")
def frozenlake(tmp_path_factory):
    server = start(tmp_path_factory, "FrozenLake-v1")
    yield server
    server.kill()


@pytest.fixture(scope="module")
def blackjack(tmp_path_factory):
    server = start(tmp_path_factory, "Blackjack-v1")
    yield server
    server.kill()


def trajectory(env, seed: int, steps: int, action_seed: int = 0):
    """Observations, rewards, flags and infos of ``steps`` steps of seeded random actions."""
    actions = env.action_space
    actions.seed(action_seed)
    record = [env.reset(seed=seed)]
    for _ in range(steps):
        result = env.step(actions.sample())
        record.append(result)
        if result[2] or result[3]:
            record.append(env.reset())
    return record


def assert_same_trajectory(local, remote):
    from conftest import same_values

    assert len(local) == len(remote)
    for i, (a, b) in enumerate(zip(local, remote)):
        assert same_values(a, b), f"step {i}: local {a!r} != remote {b!r}"


@pytest.mark.parametrize(
    ("fixture", "env_id", "steps"),
    [("cartpole", "CartPole-v1", 300), ("frozenlake", "FrozenLake-v1", 200), ("blackjack", "Blackjack-v1", 100),
     ("toy", TOY_ID, 60)],
)  # fmt: skip
def test_seeded_run_gives_the_same_trajectory_locally_and_remotely(request, fixture, env_id, steps):
    server = request.getfixturevalue(fixture)
    local = gym.make(env_id)
    remote = RemoteEnv(server.address)
    try:
        assert remote.observation_space == local.observation_space
        assert remote.action_space == local.action_space
        assert_same_trajectory(trajectory(local, 42, steps), trajectory(remote, 42, steps))
        # a different seed gives a different (and again identical) run
        assert_same_trajectory(trajectory(local, 7, 20, 1), trajectory(remote, 7, 20, 1))
    finally:
        remote.close()
        local.close()


def test_toy_trajectory_really_carries_every_value_type(toy):
    remote = RemoteEnv(toy.address)
    obs, info = remote.reset(seed=1)
    remote.close()
    assert isinstance(obs["pair"], tuple) and obs["pair"][1].dtype == np.float64
    assert obs["pos"].dtype == np.float32 and obs["flags"].dtype == np.int8
    assert type(info["np_float"]) is np.float32 and type(info["np_bool"]) is np.bool_
    assert info["tuple"] == (1, "two", 3.0) and info["int_keys"] == {0: "zero", 1: "one"}
    assert info["nested"]["inf"] == float("inf") and info["lookalike"] == {"$nd": "not a tag"}
    assert info["text"] == "ünïcode"


def test_registered_remote_env_passes_gymnasiums_check_env(cartpole):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(REMOTE_TEST_ID, address=cartpole.address, render_mode="rgb_array")
    try:
        check_env(env.unwrapped)
    finally:
        env.close()


def test_remote_env_passes_sb3_check_env(toy, cartpole):
    from stable_baselines3.common.env_checker import check_env

    for server in (cartpole, toy):
        env = RemoteEnv(server.address)
        try:
            check_env(env, warn=False)
        finally:
            env.close()


def test_render_rgb_array_frames_equal_the_local_ones(cartpole, toy):
    for server, env_id in ((cartpole, "CartPole-v1"), (toy, TOY_ID)):
        local = gym.make(env_id, render_mode="rgb_array")
        remote = RemoteEnv(server.address, render_mode="rgb_array")
        try:
            local.reset(seed=3)
            remote.reset(seed=3)
            for action in (local.action_space.sample(), local.action_space.sample()):
                local.step(action)
                remote.step(action)
                expected, frame = local.render(), remote.render()
                assert frame.dtype == np.uint8 and frame.shape == expected.shape
                assert np.array_equal(frame, expected)
        finally:
            remote.close()
            local.close()


def test_render_without_a_render_mode_returns_none_like_the_local_env(toy):
    remote = RemoteEnv(toy.address)
    remote.reset(seed=0)
    assert remote.render() is None
    remote.close()


def test_handshake_exports_metadata_and_percept_names(toy):
    remote = RemoteEnv(toy.address, env_id=TOY_ID)
    assert remote.metadata == {"render_modes": ["rgb_array"], "render_fps": 7}
    assert remote.unwrapped.percept_names == ("x", "y")
    assert remote.remote_env_id == TOY_ID
    assert repr(remote) == f"<RemoteEnv {TOY_ID} at {toy.address}>"
    remote.close()


def test_client_config_is_layered_over_the_server_config(toy):
    remote = RemoteEnv(toy.address, config={"horizon": 3})
    remote.reset(seed=0)
    flags = [remote.step(remote.action_space.sample())[3] for _ in range(3)]
    remote.close()
    assert flags == [False, False, True]


def test_bad_client_config_and_wrong_env_id_raise_creation_errors(toy):
    with pytest.raises(RemoteEnvCreationError) as caught:
        RemoteEnv(toy.address, config={"speed": 1})
    assert str(caught.value) == (f"{toy.address}: cannot make {TOY_ID!r}: ValueError: unknown config key 'speed'")
    with pytest.raises(RemoteEnvCreationError) as caught:
        RemoteEnv(toy.address, env_id="pharos-accel-v0")
    assert str(caught.value) == f"{toy.address}: this server serves {TOY_ID!r}, not 'pharos-accel-v0'"


def test_an_env_exception_is_reported_and_needs_a_reset(toy):
    remote = RemoteEnv(toy.address)
    remote.reset(seed=0, options={"explode": True})
    with pytest.raises(RemoteEnvException) as caught:
        remote.step(remote.action_space.sample())
    assert str(caught.value) == f"{toy.address}: step: RuntimeError: toy env exploded"
    assert caught.value.remote_type == "RuntimeError" and not caught.value.fatal
    with pytest.raises(ResetNeededError):
        remote.step(remote.action_space.sample())
    remote.reset(seed=0)
    remote.step(remote.action_space.sample())
    remote.close()


def test_close_ends_the_server_side_env_and_reconnect_starts_a_fresh_one(cartpole):
    remote = RemoteEnv(cartpole.address)
    remote.reset(seed=0)
    remote.step(0)
    remote.close()
    remote.close()  # idempotent
    assert cartpole.wait_for_log("connection closed").count("connection closed") >= 1
    with pytest.raises(RemoteConnectionError) as caught:
        remote.step(0)
    assert str(caught.value) == f"{cartpole.address}: not connected (closed); call reconnect()"
    remote.reconnect()
    with pytest.raises(ResetNeededError):  # a fresh environment
        remote.step(0)
    local = gym.make("CartPole-v1")
    assert_same_trajectory(trajectory(local, 5, 30), trajectory(remote, 5, 30))
    remote.close()


def test_concurrent_clients_get_independent_environments(frozenlake):
    local = gym.make("FrozenLake-v1")
    expected = {seed: trajectory(local, seed, 150, seed) for seed in range(6)}
    results, errors = {}, []

    def run(seed):
        try:
            remote = RemoteEnv(frozenlake.address)
            try:
                results[seed] = trajectory(remote, seed, 150, seed)
            finally:
                remote.close()
        except Exception as error:
            errors.append(error)

    threads = [threading.Thread(target=run, args=(seed,)) for seed in expected]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(60)
    assert not errors
    assert not any(thread.is_alive() for thread in threads)
    for seed, record in expected.items():
        assert_same_trajectory(record, results[seed])


def test_sb3_dqn_learns_against_a_remote_env(cartpole):
    from stable_baselines3 import DQN

    env = RemoteEnv(cartpole.address)
    try:
        model = DQN("MlpPolicy", env, learning_starts=50, buffer_size=1000, train_freq=4, batch_size=32, seed=0,
                    policy_kwargs={"net_arch": [16]}, device="cpu")  # fmt: skip
        model.learn(total_timesteps=300)
        assert model.num_timesteps == 300
        action, _ = model.predict(env.reset(seed=0)[0], deterministic=True)
        assert env.action_space.contains(int(action))
    finally:
        env.close()


# --------------------------------------------------------------------------- Pharos/R and Icarus


def _pharos_available(env_id: str) -> bool:
    try:
        import envs  # noqa: F401

        gym.make(env_id).close()
    except Exception:
        return False
    return True


@pytest.fixture(scope="module")
def pharos_accel(tmp_path_factory):
    if not _pharos_available("pharos-accel-v0"):
        pytest.skip("pharos-accel-v0 is not available yet")
    server = start(tmp_path_factory, "pharos-accel-v0")
    yield server
    server.kill()


def test_pharos_accel_same_trajectory_and_info(pharos_accel):
    local = gym.make("pharos-accel-v0")
    remote = RemoteEnv(pharos_accel.address, env_id="pharos-accel-v0")
    try:
        assert remote.unwrapped.percept_names == local.unwrapped.percept_names
        # the task facts cross too, so Icarus needs no discretizer in its config on a remote env
        assert default_discretizer_of(remote) == default_discretizer_of(local) == ACCEL_V0_BINS
        assert_same_trajectory(trajectory(local, 11, 150), trajectory(remote, 11, 150))
    finally:
        remote.close()
        local.close()


def test_pharos_remote_v0_is_registered_and_renders(pharos_accel):
    remote = gym.make("pharos-remote-v0", address=pharos_accel.address, env_id="pharos-accel-v0",
                      render_mode="rgb_array")  # fmt: skip
    local = gym.make("pharos-accel-v0", render_mode="rgb_array")
    try:
        remote.reset(seed=2)
        local.reset(seed=2)
        assert np.array_equal(remote.render(), local.render())
    finally:
        remote.close()
        local.close()


def test_icarus_learns_the_same_against_a_remote_pharos(pharos_accel):
    try:
        from icarus import Icarus
    except ImportError:
        pytest.skip("icarus.Icarus is not available yet")
    discretizer = {"speed": {"low": 0, "high": 120, "bins": 6}, "gap_ahead": [0, 100, 200, 500]}
    grid = [np.array([s, g], dtype=np.float32) for s in range(0, 120, 10) for g in (50, 150, 400)]

    def learned_policy(env):
        model = Icarus(env, discretizer=discretizer, seed=0)
        model.learn(total_timesteps=300)
        assert model.num_timesteps == 300
        return [int(model.predict(obs, deterministic=True)[0]) for obs in grid]

    local = gym.make("pharos-accel-v0")
    remote = RemoteEnv(pharos_accel.address, env_id="pharos-accel-v0")
    try:
        expected = learned_policy(local)
        assert learned_policy(remote) == expected
        assert len(set(expected)) > 1  # it learned something state-dependent
    finally:
        remote.close()
        local.close()


@pytest.fixture(scope="module")
def pharos_multilane(tmp_path_factory):
    if not _pharos_available("pharos-multilane-v0"):
        pytest.skip("pharos-multilane-v0 is not available yet")
    server = start(tmp_path_factory, "pharos-multilane-v0")
    yield server
    server.kill()


def test_pharos_multilane_same_trajectory(pharos_multilane):
    local = gym.make("pharos-multilane-v0")
    remote = gym.make("pharos-remote-v0", address=pharos_multilane.address, env_id="pharos-multilane-v0")
    try:
        assert remote.action_space == local.action_space
        assert_same_trajectory(trajectory(local, 3, 150), trajectory(remote, 3, 150))
    finally:
        remote.close()
        local.close()


def test_pharos_client_config_and_its_validation_error(pharos_accel):
    local = gym.make("pharos-accel-v0", config={"speed_limit_ftps": 50.0})
    remote = RemoteEnv(pharos_accel.address, config={"speed_limit_ftps": 50.0})
    try:
        assert_same_trajectory(trajectory(local, 1, 40), trajectory(remote, 1, 40))
        assert remote.reset(seed=0)[1]["speed_limit_ftps"] == 50.0
    finally:
        remote.close()
        local.close()
    with pytest.raises(RemoteEnvCreationError) as caught:
        RemoteEnv(pharos_accel.address, config={"no_such_key": 1})
    assert caught.value.code == "make_failed" and "no_such_key" in str(caught.value)


def test_a_remote_step_after_a_pharos_lap_ended_needs_a_reset(pharos_accel):
    remote = RemoteEnv(pharos_accel.address, config={"max_lap_time_s": 0.5})  # one decision per lap
    try:
        remote.reset(seed=0)
        assert remote.step(6)[3] is True
        with pytest.raises(ResetNeededError) as caught:
            remote.step(6)  # the local env's gymnasium ResetNeeded, as the same client error
        assert isinstance(caught.value, gym.error.ResetNeeded) and not caught.value.fatal
        assert "the lap has ended (terminated or truncated): call reset() before step()" in str(caught.value)
        remote.reset(seed=0)
        assert remote.step(6)[3] is True
    finally:
        remote.close()


def test_the_welcome_exports_every_task_fact_icarus_reads():
    from pharos_remote.protocol import EXPORTED_ATTRIBUTES

    assert set(TASK_FACTS) <= set(EXPORTED_ATTRIBUTES)
    assert "default_discretizer" not in EXPORTED_ATTRIBUTES  # the bins are the agent's, not the env's
