"""SB3's calling styles with Icarus in DQN's place: ``Icarus(policy, env)``, env ids, ``save("x")`` /
``load("x")`` without a suffix, ``get_parameters`` / ``set_parameters``."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401 - registers the Pharos/R ids, as a user does before gym.make
from icarus import Icarus

ENV_ID = "pharos-accel-v0"


def greedy_rollout(model, steps: int = 150) -> list[tuple[int, float]]:
    """SB3's getting-started loop on ``model.get_env()``: predict, step; the actions and rewards."""
    vec_env = model.get_env()
    obs = vec_env.reset()
    taken = []
    for _ in range(steps):
        action, _state = model.predict(obs, deterministic=True)
        obs, reward, _done, _info = vec_env.step(action)
        taken.append((int(action[0]), float(reward[0])))
    return taken


def test_the_getting_started_snippet_with_icarus_for_dqn(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    model = Icarus("TabularPolicy", ENV_ID, verbose=1, seed=0)
    model.learn(total_timesteps=1_500)
    printed = capsys.readouterr().out
    assert f"Creating environment from the given name '{ENV_ID}'" in printed
    assert "rollout/" in printed and "train/" in printed  # the logger's table, as SB3's verbose=1
    driven = greedy_rollout(model)
    # The id is gym.make(ENV_ID): the same agent as one given that env object.
    same = Icarus(gym.make(ENV_ID), seed=0).learn(1_500)
    assert model.q_table.values == same.q_table.values
    assert driven == greedy_rollout(same)
    model.save("icarus_accel")
    del model
    model = Icarus.load("icarus_accel", env=gym.make(ENV_ID))
    assert (tmp_path / "icarus_accel.npz").exists() and not (tmp_path / "icarus_accel").exists()
    assert model.q_table.values == same.q_table.values
    assert greedy_rollout(model) == greedy_rollout(same)


def q_after(agent_factory) -> list[float]:
    return agent_factory().learn(300).q_table.values


def test_every_way_of_naming_policy_and_env_gives_the_same_agent():
    expected = q_after(lambda: Icarus(gym.make(ENV_ID), seed=3))
    factories = [
        lambda: Icarus(env=gym.make(ENV_ID), seed=3),
        lambda: Icarus("TabularPolicy", gym.make(ENV_ID), seed=3),
        lambda: Icarus(policy="TabularPolicy", env=ENV_ID, seed=3),
        lambda: Icarus("TabularPolicy", env=ENV_ID, seed=3),
        lambda: Icarus(ENV_ID, seed=3),  # a registered id alone is the env
    ]
    for factory in factories:
        assert q_after(factory) == expected


@pytest.mark.parametrize(
    ("args", "kwargs", "message"),
    [
        (
            ("MlpPolicy", ENV_ID),
            {},
            "Icarus is tabular and has no 'MlpPolicy': pass 'TabularPolicy' (or only the env), "
            "e.g. Icarus('TabularPolicy', env)",
        ),
        (
            ("CnnPolicy",),
            {"env": ENV_ID},
            "Icarus is tabular and has no 'CnnPolicy': pass 'TabularPolicy' (or only the env), "
            "e.g. Icarus('TabularPolicy', env)",
        ),
        (
            ("TabularPolicy", "pharos-nope-v0"),
            {},
            "no gymnasium environment 'pharos-nope-v0' is registered; for the Pharos/R ids (pharos-accel-v0, ...) "
            "run `import envs` first",
        ),
        (
            ("pharos-nope-v0",),
            {},
            "'pharos-nope-v0' is neither a policy ('TabularPolicy') nor a registered gymnasium id; for the "
            "Pharos/R ids (pharos-accel-v0, ...) run `import envs` first",
        ),
        (("QPolicy", ENV_ID), {}, "unknown policy 'QPolicy': Icarus takes 'TabularPolicy'"),
        (
            ("TabularPolicy",),
            {},
            "Icarus needs an environment; to use a saved agent without one, call Icarus.load(path)",
        ),
        ((), {}, "Icarus needs an environment; to use a saved agent without one, call Icarus.load(path)"),
    ],
)
def test_a_policy_icarus_lacks_or_an_unknown_id_is_a_one_line_error(args, kwargs, message):
    with pytest.raises(ValueError) as error:
        Icarus(*args, **kwargs)
    assert str(error.value) == message


def test_two_envs_are_refused():
    env = gym.make("FrozenLake-v1")
    with pytest.raises(ValueError) as error:
        Icarus(env, env)
    assert str(error.value).startswith("policy must be 'TabularPolicy', got <")


# save / load without a suffix ----------------------------------------------------------------
def test_save_appends_npz_to_a_path_without_suffix_and_load_finds_it(tmp_path):
    agent = Icarus(gym.make("FrozenLake-v1"), seed=0).learn(200)
    agent.save(tmp_path / "frozen")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frozen.npz"]
    for path in (tmp_path / "frozen", tmp_path / "frozen.npz", str(tmp_path / "frozen")):
        assert Icarus.load(path).q_table.values == agent.q_table.values
    agent.save(tmp_path / "frozen.v1")  # a suffix is kept, as SB3 keeps one
    assert (tmp_path / "frozen.v1").exists()
    assert Icarus.load(tmp_path / "frozen.v1").q_table.values == agent.q_table.values


def test_load_of_a_missing_file_names_the_path_given(tmp_path):
    with pytest.raises(FileNotFoundError) as error:
        Icarus.load(tmp_path / "nothing")
    assert str(error.value) == f"{tmp_path / 'nothing'}: no such Icarus save file"


# get_parameters / set_parameters -------------------------------------------------------------
DETERMINISTIC_PARAMETERS = {
    "q",
    "model.pairs",
    "model.next_state",
    "model.reward",
    "model.terminal",
    "model.count",
    "model.pred_indptr",
    "model.pred_keys",
    "queue.keys",
    "queue.priorities",
}


@pytest.fixture(scope="module")
def trained():
    return Icarus(gym.make(ENV_ID), seed=1, planning_limit=2).learn(1_000)


def test_get_parameters_are_the_learned_arrays(trained, same):
    params = trained.get_parameters()
    assert set(params) == DETERMINISTIC_PARAMETERS
    assert (
        params["q"].shape == (trained.interface.n_states, 7)
        and params["q"].tolist() == trained.q_table.to_array().tolist()
    )
    assert params["model.count"].sum() == 1_000 and len(params["queue.keys"]) == len(trained.learner.queue) > 0
    params["q"][:] = 99.0  # a copy
    assert 99.0 not in trained.q_table.values
    counts = Icarus(gym.make("FrozenLake-v1"), model="counts", planning="dyna", seed=0).learn(50).get_parameters()
    assert set(counts) == {
        "q",
        "model.pairs",
        "model.count",
        "model.reward",
        "model.outcome_indptr",
        "model.outcome_states",
        "model.outcome_counts",
        "model.pred_indptr",
        "model.pred_keys",
    }


def test_set_parameters_makes_an_agent_the_same_learner(trained, same, tmp_path):
    fresh = Icarus(gym.make(ENV_ID), seed=9, planning_limit=2)
    fresh.set_parameters(trained.get_parameters())
    assert same(fresh.get_parameters(), trained.get_parameters())
    probes = [np.array([s, g], np.float32) for s in (0.0, 30.0, 64.0, 90.0) for g in (10.0, 150.0, 500.0)]
    assert [fresh.predict(o, deterministic=True)[0] for o in probes] == [
        trained.predict(o, deterministic=True)[0] for o in probes
    ]
    # Draining the queue (planning on the same model from the same priorities) agrees to the bit.
    copy = Icarus(gym.make(ENV_ID), seed=9, planning_limit=2)
    copy.set_parameters(trained.get_parameters())
    fresh.learner.sweep(10**6)
    copy.learner.sweep(10**6)
    assert fresh.q_table.values == copy.q_table.values and len(fresh.learner.queue) == 0
    # From a save file, suffix or not; its last observation is not a parameter.
    trained.save(tmp_path / "trained")
    other = Icarus(gym.make(ENV_ID), seed=9, planning_limit=2)
    other.set_parameters(tmp_path / "trained")
    assert same(other.get_parameters(), trained.get_parameters())
    assert other.num_timesteps == 0 and other.alpha == trained.alpha  # counters and settings stay


def test_set_parameters_without_exact_match_replaces_only_the_groups_given(trained):
    agent = Icarus(gym.make(ENV_ID), seed=9)
    agent.set_parameters({"q": trained.q_table.to_array()}, exact_match=False)
    assert agent.q_table.values == trained.q_table.values
    assert (
        agent.world_model.pairs == [] and agent.q_table.state_values == trained.q_table.to_array().max(axis=1).tolist()
    )


def test_set_parameters_refuses_what_does_not_fit_and_changes_nothing(trained):
    agent = Icarus(gym.make(ENV_ID), seed=9)
    n_states = agent.interface.n_states
    params = trained.get_parameters()
    cases = [
        (
            {**params, "weights": np.zeros(3)},
            True,
            "no parameter 'weights' in this agent; its parameters: model.count, model.next_state, model.pairs, "
            "model.pred_indptr, model.pred_keys, model.reward, model.terminal, q, queue.keys, queue.priorities",
        ),
        (
            {k: v for k, v in params.items() if k != "queue.keys"},
            True,
            "parameter 'queue.keys' missing (exact_match=True needs all of them)",
        ),
        (
            {"q": params["q"], "model.pairs": params["model.pairs"]},
            False,
            "parameter 'model.next_state' missing: the model arrays go together",
        ),
        (
            {"q": np.zeros((2, 7))},
            False,
            f"invalid parameters: its Q-table has shape (2, 7), expected ({n_states}, 7)",
        ),
        (
            {"q": np.full((n_states, 7), np.nan)},
            False,
            "invalid parameters: member 'q' holds values that are not finite numbers",
        ),
        (
            {**params, "model.count": np.zeros_like(params["model.count"])},
            True,
            f"invalid parameters: pair {params['model.pairs'][0]} is listed as tried with a count of 0",
        ),
    ]
    before = agent.get_parameters()
    for given, exact, message in cases:
        with pytest.raises(ValueError) as error:
            agent.set_parameters(given, exact_match=exact)
        assert str(error.value) == message
        assert all(np.array_equal(agent.get_parameters()[k], v) for k, v in before.items())
