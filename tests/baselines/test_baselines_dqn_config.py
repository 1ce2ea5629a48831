"""The DQN agent section maps onto SB3's DQN keywords; a bad key or value is a ConfigError."""

from __future__ import annotations

import pytest
from torch import nn

from baselines.dqn_config import DqnConfig
from baselines.observation_scaling import BoxScaling
from icarus_common.errors import ConfigError
from lab.run.experiment import validate_experiment


def experiment(agent: dict) -> dict:
    return {
        "name": "t",
        "env": {"id": "pharos-accel-v0"},
        "agent": {"algorithm": "dqn", **agent},
        "budget": {"timesteps": 100},
    }


def test_defaults_are_highway_envs_published_settings_except_gamma_and_exploration():
    c = DqnConfig()
    assert (
        c.learning_rate,
        c.buffer_size,
        c.learning_starts,
        c.batch_size,
        c.train_freq,
        c.gradient_steps,
        c.target_update_interval,
        c.policy_kwargs.net_arch,
    ) == (5e-4, 15000, 200, 32, 1, 1, 50, [256, 256])
    assert c.gamma == 0.99  # highway-env's 0.8 is too short-sighted for a ~110-decision lap
    assert (c.tau, c.exploration_initial_eps, c.exploration_final_eps, c.max_grad_norm) == (1.0, 1.0, 0.05, 10.0)


def test_every_key_reaches_sb3s_dqn_under_its_own_name():
    import gymnasium as gym

    import envs  # noqa: F401
    from lab.run.algorithms import REGISTRY

    config = validate_experiment(
        experiment(
            {
                "learning_rate": 1e-3,
                "buffer_size": 1234,
                "learning_starts": 7,
                "batch_size": 16,
                "tau": 0.5,
                "gamma": 0.9,
                "train_freq": [2, "episode"],
                "gradient_steps": 3,
                "n_steps": 2,
                "target_update_interval": 11,
                "exploration_fraction": 0.25,
                "exploration_initial_eps": 0.9,
                "exploration_final_eps": 0.1,
                "max_grad_norm": 5.0,
                "policy_kwargs": {"net_arch": [8, 4], "activation_fn": "tanh"},
                "torch_num_threads": 1,
            }
        ),
        check_env=False,
    )
    model = REGISTRY["dqn"].build(config.agent_config, gym.make("pharos-accel-v0"), 0)
    assert model.learning_rate == 1e-3 and model.buffer_size == 1234 and model.learning_starts == 7
    assert model.batch_size == 16 and model.tau == 0.5 and model.gamma == 0.9 and model.n_steps == 2
    assert (model.train_freq.frequency, model.train_freq.unit.value) == (2, "episode")
    assert model.gradient_steps == 3 and model.target_update_interval == 11
    assert model.exploration_fraction == 0.25 and model.exploration_initial_eps == 0.9
    assert model.exploration_final_eps == 0.1 and model.max_grad_norm == 5.0
    import torch

    assert torch.get_num_threads() == 1
    q_net = model.q_net
    assert isinstance(q_net.features_extractor, BoxScaling)
    linears = [m for m in q_net.q_net if isinstance(m, nn.Linear)]
    assert [(m.in_features, m.out_features) for m in linears] == [(2, 8), (8, 4), (4, 7)]
    assert sum(isinstance(m, nn.Tanh) for m in q_net.q_net) == 2


@pytest.mark.parametrize(
    ("agent", "key", "message"),
    [
        ({"learning_rat": 1e-3}, "agent.learning_rat", "is an unknown key; did you mean 'learning_rate'?"),
        ({"policy": "CnnPolicy"}, "agent.policy", "is an unknown key; did you mean 'policy_kwargs'?"),
        (
            {"policy_kwargs": {"net_arch": [64], "features_extractor_class": "X"}},
            "agent.policy_kwargs.features_extractor_class",
            "is an unknown key; allowed keys: net_arch, activation_fn",
        ),
        (
            {"policy_kwargs": {"net_arch": [64, 0]}},
            "agent.policy_kwargs.net_arch.1",
            "must be an integer in [1, 4096], got 0",
        ),
        (
            {"policy_kwargs": {"activation_fn": "sigmoid"}},
            "agent.policy_kwargs.activation_fn",
            "must be one of 'relu', 'tanh', 'elu', 'leaky_relu', got 'sigmoid'",
        ),
        ({"gamma": 1.5}, "agent.gamma", "must be in [0, 1], got 1.5"),
        (
            {"gradient_steps": 0},
            "agent.gradient_steps",
            "must be at least 1, or -1 (as many as env steps); 0 would never train",
        ),
        (
            {"train_freq": [4, "lap"]},
            "agent.train_freq",
            "must be an integer N or a pair [N, 'step' | 'episode'], got [4, 'lap']",
        ),
        ({"buffer_size": "big"}, "agent.buffer_size", "must be an integer in (0, 10000000], got 'big'"),
        (
            {"exploration_initial_eps": 0.1, "exploration_final_eps": 0.5},
            "agent",
            ": exploration_final_eps (0.5) is above exploration_initial_eps (0.1)",
        ),
    ],
)
def test_a_bad_dqn_key_or_value_is_a_config_error_naming_it(agent, key, message):
    with pytest.raises(ConfigError) as error:
        validate_experiment(experiment(agent), source="dqn.yaml", check_env=False)
    assert error.value.key == key
    assert str(error.value) == f"dqn.yaml: {key}{'' if message.startswith(':') else ' '}{message}"


def test_a_bad_key_is_a_one_line_cli_error_not_a_traceback(tmp_path, capsys):
    from lab.cli import main

    path = tmp_path / "dqn.yaml"
    path.write_text("name: t\nagent: {algorithm: dqn, target_update: 5}\nbudget: {timesteps: 10}\n")
    assert main(["train", str(path), "--out", str(tmp_path / "run"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "agent.target_update is an unknown key" in err[0] and "target_update_interval" in err[0]
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize(
    ("name", "env_id", "algorithm"),
    [
        ("dqn_accel", "pharos-accel-v0", "dqn"),
        ("dqn_multilane", "pharos-multilane-v0", "dqn"),
        ("rule_based_accel", "pharos-accel-v0", "rule_based"),
        ("rule_based_multilane", "pharos-multilane-v0", "rule_based"),
    ],
)
def test_the_shipped_configs_validate(name, env_id, algorithm):
    from pathlib import Path

    from lab.run.experiment import load_experiment_config

    config = load_experiment_config(Path(__file__).parents[2] / "configs" / f"{name}.yaml")
    assert (config.env.id, config.agent["algorithm"]) == (env_id, algorithm)
    if algorithm == "dqn":
        assert config.budget.timesteps is not None  # its epsilon schedule needs a step budget
        assert config.agent_config == DqnConfig(exploration_fraction=0.3)  # the files spell out the defaults
