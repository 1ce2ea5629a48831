"""Stack configs: the shipped files, clear ConfigErrors naming the key, and the safety layer."""

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from envs.commands import encode_command
from icarus_common.errors import ConfigError
from lab.run.algorithms import get_algorithm
from lab.run.experiment import load_experiment_config, load_experiment_data, validate_experiment
from lab.run.yaml_io import load_yaml_file
from subsumption.stack import SubsumptionStack
from subsumption.stack_config import StackConfig

CONFIGS = Path(__file__).resolve().parents[2] / "configs"

EXPERIMENT = """\
name: stack
env: {{id: {env}, config: {{}}}}
agent:
  algorithm: subsumption
  layers:
{layers}
budget: {{timesteps: 100}}
"""

ACCELERATION = """\
    - name: acceleration
      type: icarus
      channel: longitudinal
      percepts: [speed, gap_ahead]"""


def write(tmp_path, layers, env="pharos-multilane-v0"):
    path = tmp_path / "stack.yaml"
    path.write_text(EXPERIMENT.format(env=env, layers=layers))
    return path


def test_the_shipped_stack_is_the_default_stack_and_the_variant_differs_only_in_applicability():
    close = load_experiment_config(CONFIGS / "multilane_subsumption.yaml")
    always = load_experiment_config(CONFIGS / "multilane_subsumption_always.yaml")
    assert close.agent_config == StackConfig()
    a, b = close.agent_config.model_dump(), always.agent_config.model_dump()
    assert a["layers"][0].pop("applicability") == {"percept": "gap_ahead", "below": 200.0}
    assert b["layers"][0].pop("applicability") == "always"
    assert a == b
    # The monolithic Icarus discretises the union of the stack's percepts with the same bins.
    mono = load_experiment_config(CONFIGS / "icarus_multilane.yaml")
    assert mono.agent_config.discretizer == close.agent_config.model_dump()["discretizer"]
    used = {p for layer in close.agent_config.layers for p in layer.percepts}
    assert used == set(mono.agent_config.discretizer)


def test_uniform_bins_in_the_stack_discretizer_reach_the_module_as_their_edges(tmp_path):
    # {low, high, bins} in the shared discretizer (configs/accel.yaml's speed bins): 4 bins of 2.5 ft/s here.
    path = tmp_path / "stack.yaml"
    path.write_text(
        EXPERIMENT.format(env="pharos-accel-v0", layers=ACCELERATION).replace(
            "  layers:\n",
            "  discretizer: {speed: {low: -1.25, high: 8.75, bins: 4}, gap_ahead: [0, 25, 501]}\n  layers:\n",
        )
    )
    config = load_experiment_config(path)
    stack = SubsumptionStack(gym.make("pharos-accel-v0"), config.agent_config, seed=0)
    interface = stack.module("acceleration").learner.interface
    assert interface.discretizer.to_spec() == {"speed": [-1.25, 1.25, 3.75, 6.25, 8.75], "gap_ahead": [0.0, 25.0, 501.0]}
    assert interface.state(np.array([5.0, 30.0], dtype=np.float32)) == 2 * 2 + 1  # speed bin 2, gap bin 1


def test_resolved_config_reloads_to_the_same_stack(tmp_path):
    config = load_experiment_config(CONFIGS / "multilane_subsumption.yaml")
    path = tmp_path / "resolved.yaml"
    path.write_text(config.to_yaml())
    assert load_experiment_config(path).to_dict() == config.to_dict()


def test_compare_file_names_every_method_of_the_issue():
    data = load_yaml_file(CONFIGS / "compare_multilane.yaml")
    algorithms = {
        name: load_experiment_data(CONFIGS / m["experiment"])["agent"]["algorithm"]
        for name, m in data["methods"].items()
    }
    assert sorted(algorithms.values()) == ["dqn", "icarus", "rule_based", "subsumption", "subsumption"]
    assert data["env"]["id"] == "pharos-multilane-v0" and data["reference"] == "rule_based"


@pytest.mark.parametrize(
    "layers, key, words",
    [
        (
            "    - {name: a, type: learner9000, channel: lateral, percepts: [speed]}",
            "agent.layers.0.type",
            "unknown module type; registered module types: icarus",
        ),
        (
            ACCELERATION + "\n    - {name: b, type: icarus, channel: sideways, percepts: [gap_ahead]}",
            "agent.layers.1.channel",
            "must be one of 'longitudinal', 'lateral', got 'sideways'",
        ),
        (
            "    - {name: a, type: icarus, channel: lateral, percepts: [gap_ahead, gap_ahead_lft]}",
            "agent.layers.0.percepts",
            "unknown percept 'gap_ahead_lft'",
        ),
        (
            "    - {name: a, type: icarus, channel: lateral, percepts: [gap_ahead], applicability: {percept: gap, below: 3}}",
            "agent.layers.0.applicability.percept",
            "unknown percept 'gap'",
        ),
        (
            "    - {name: a, type: icarus, channel: lateral, percepts: [gap_ahead], learner: {alpha: 2}}",
            "agent.layers.0.learner.alpha",
            "must be in (0, 1], got 2",
        ),
        (
            "    - {name: a, type: icarus, channel: lateral, percepts: [gap_ahead], rewards: {}}",
            "agent.layers.0.rewards",
            "is an unknown key; did you mean 'reward'?",
        ),
        ("    - {name: a, type: safety_brake, channel: lateral}", "agent.layers.0.channel", "'longitudinal'"),
        (
            "    - {name: a, type: icarus, channel: lateral, percepts: [closing_speed]}",
            "agent.layers.0.percepts",
            "percept 'closing_speed' has no bins in discretizer",
        ),
    ],
)
def test_bad_layers_are_config_errors_naming_the_file_and_key(tmp_path, layers, key, words):
    path = write(tmp_path, layers)
    with pytest.raises(ConfigError) as caught:
        load_experiment_config(path)
    assert caught.value.key == key
    assert caught.value.source == str(path)
    assert words in str(caught.value)


def test_a_percept_the_env_lacks_is_a_config_error_when_the_stack_is_built(tmp_path):
    path = write(
        tmp_path,
        ACCELERATION + "\n    - {name: lc, type: icarus, channel: lateral, percepts: [lane_index]}",
        env="pharos-accel-v0",
    )
    with pytest.raises(ConfigError) as caught:  # the stack is built once when the file is loaded (issue 17)
        load_experiment_config(path)
    assert caught.value.key == "agent.layers.1.percepts"
    assert str(caught.value).startswith(f"{path}: agent.layers.1.percepts: percept 'lane_index' is not in the ")


SAFETY = (
    """\
    - name: safety
      type: safety_brake
      percepts: [speed, gap_ahead]
      applicability: {percept: gap_ahead, below: 25}
      acceleration_ftps2: -20
"""
    + ACCELERATION
)


def test_a_safety_layer_from_config_brakes_at_a_critical_gap_and_suppresses_the_acceleration_module(tmp_path):
    config = load_experiment_config(write(tmp_path, SAFETY, env="pharos-accel-v0"))
    env = config.make_env()
    stack = get_algorithm("subsumption").build(config.agent_config, env, 0)
    assert [m.name for m in stack.modules] == ["safety", "acceleration"]
    accel = stack.module("acceleration").learner
    accel.q_table.update(accel.q_table.key(accel.interface.state(np.array([50.0, 10.0])), 6), 1.0, 1.0)  # +20 best
    decision, _ = stack.decide(np.array([50.0, 10.0], dtype=np.float32), deterministic=True)
    assert decision.action == encode_command(-20, lateral=False) == 0
    assert decision.winners == {"longitudinal": 0, "lateral": None} and decision.suppressed == [1]
    decision, _ = stack.decide(np.array([0.0, 10.0], dtype=np.float32), deterministic=True)
    assert decision.action == 3  # at a standstill: 0 ft/s^2, not filtered
    decision, _ = stack.decide(np.array([50.0, 25.0], dtype=np.float32), deterministic=True)
    assert decision.winners["longitudinal"] == 1 and decision.suppressed == []


def test_safety_layer_in_a_real_lap_every_step_goes_to_exactly_one_longitudinal_module():
    """Behind a 40 ft/s leader, learning: the safety layer takes the steps with a critical gap."""
    env = gym.make(
        "pharos-accel-v0", config={"zombies": {"count": 1, "first_position_ft": 300.0, "desired_speeds_ftps": [40.0]}}
    )
    layers = validate_experiment(
        {
            "name": "s",
            "budget": {"timesteps": 1},
            "env": {"id": "pharos-accel-v0"},
            "agent": {
                "algorithm": "subsumption",
                "layers": [
                    {"name": "safety", "type": "safety_brake", "applicability": {"percept": "gap_ahead", "below": 25}},
                    {
                        "name": "acceleration",
                        "type": "icarus",
                        "channel": "longitudinal",
                        "percepts": ["speed", "gap_ahead"],
                        "learner": {"epsilon": 1.0},
                    },
                ],
            },
        }
    ).agent_config  # random driving: it closes in on the leader
    stack = SubsumptionStack(env, layers, seed=1)
    executed = []  # (gap ahead when the command was chosen, acceleration executed)
    previous = {"obs": None}

    def record(local_vars, _globals):
        decided_on = previous["obs"]  # None: the first step of a lap, from 300 ft behind the leader
        gap = 300.0 if decided_on is None else float(decided_on[1])
        executed.append((gap, local_vars["infos"][0]["acceleration_ftps2"]))
        previous["obs"] = None if local_vars["dones"][0] else local_vars["new_obs"][0]

    stack.learn(1500, callback=_Every(record))
    safety, accel = stack.wins
    assert safety > 0 and safety + accel == 1500
    assert stack.module("acceleration").learner.num_timesteps == accel
    assert stack.suppressions == [0, safety]
    critical = [(gap, a) for gap, a in executed if gap < 25]
    assert len(critical) == safety
    assert {a for _, a in critical} <= {-20.0, 0.0}


class _Every:
    """A callable callback (SB3 wraps it in ConvertCallback): calls ``fn`` on every step."""

    def __init__(self, fn):
        self.fn = fn

    def __call__(self, local_vars, global_vars):
        self.fn(local_vars, global_vars)
        return True
