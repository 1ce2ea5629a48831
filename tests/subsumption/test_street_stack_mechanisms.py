"""The street stack's mechanisms: percept-combining conditions, per-module learner settings, a module
episode that ends where the module stops applying, most-cautious arbitration, every applicable
module learning, and configs/street_stack_v0.yaml, each against hand-computed answers."""

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import envs  # noqa: F401  (registers the ids)
from icarus_common.errors import ConfigError, validate_model
from lab.run.yaml_io import load_yaml_file
from subsumption.applicability import ConditionConfig, compile_condition
from subsumption.arbiter import Arbiter
from subsumption.module import Module
from subsumption.module_rewards import ModuleReward
from subsumption.percept_view import PerceptView
from subsumption.stack import SubsumptionStack
from subsumption.stack_config import DEFAULT_LAYERS, StackConfig
from tests.subsumption.test_subsumption_arbitration import Scripted

ROOT = Path(__file__).resolve().parents[2]
NAMES = ("speed", "gap_ahead", "distance_to_stop_line", "light_state")
SPACE = spaces.Box(low=np.zeros(4, np.float32), high=np.array([131, 500, 500, 3], np.float32))


def obs(speed=40.0, gap=500.0, line=500.0, light=0.0):
    return np.array([speed, gap, line, light], dtype=np.float32)


def cond(config):
    return compile_condition(ConditionConfig.model_validate(config), NAMES)


STOPPABLE = {"stoppable": {"distance": "distance_to_stop_line", "speed": "speed", "braking_ftps2": 20.0}}


@pytest.mark.parametrize(
    "condition, values, expected",
    [
        # 40 ft/s at 20 ft/s^2 stops in 40^2 / (2 x 20) = 40 ft: 40 ft to the line is still a stop, 39 is not
        (STOPPABLE, {"speed": 40, "line": 40}, True),
        (STOPPABLE, {"speed": 40, "line": 39}, False),
        # at 10 ft/s^2 the same stop takes 80 ft
        ({"stoppable": {"distance": "distance_to_stop_line", "braking_ftps2": 10}}, {"speed": 40, "line": 79}, False),
        ({"percept": "light_state", "in": [2, 3]}, {"light": 2}, True),
        ({"percept": "light_state", "in": [2, 3]}, {"light": 1}, False),
        ({"percept": "distance_to_stop_line", "at_least": 0}, {"line": 0}, True),  # inclusive, unlike above
        ({"percept": "distance_to_stop_line", "above": 0}, {"line": 0}, False),
        ({"percept": "gap_ahead", "at_least": 25, "below": 200}, {"gap": 200}, False),
        ({"all": [{"percept": "light_state", "in": [2, 3]}, STOPPABLE]}, {"light": 3, "speed": 0, "line": 5}, True),
        ({"all": [{"percept": "light_state", "in": [2, 3]}, STOPPABLE]}, {"light": 3, "speed": 44, "line": 48}, False),
    ],
)
def test_conditions_that_combine_percepts(condition, values, expected):
    assert cond(condition)(obs(**values)) is expected


def test_condition_forms_round_trip_and_list_their_percepts():
    config = ConditionConfig.model_validate({"all": [{"percept": "light_state", "in": [2, 3]}, STOPPABLE]})
    assert config.model_dump() == {"all": [{"percept": "light_state", "in": [2.0, 3.0]}, STOPPABLE]}
    assert config.percepts() == ("light_state", "distance_to_stop_line", "speed")


@pytest.mark.parametrize(
    "condition, message",
    [
        (
            {"percept": "light_state", "in": [2], "below": 3},
            "'in' cannot be combined with 'below', 'above' or 'at_least'",
        ),
        ({"percept": "speed", "above": 1, "at_least": 1}, "give 'above' or 'at_least', not both"),
        ({"percept": "speed", "at_least": 5, "below": 5}, "'at_least' (5.0) must be less than 'below' (5.0)"),
        ({"in": [1]}, "'in' needs a 'percept'"),
        ({"stoppable": {"distance": "nowhere"}}, "unknown percept 'nowhere'"),
    ],
)
def test_bad_conditions_name_the_problem(condition, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        ConditionConfig.model_validate(condition)


def scripted(name, index, condition="always", exits=False):
    view = PerceptView(SPACE, NAMES, ["speed", "gap_ahead"], "longitudinal")
    return Module(name, "scripted", Scripted(index), view, cond(condition), ModuleReward(), True, exits)


INFO = {
    "rewards": {"progress": 10.0, "speed_limit": 0.0, "collision": 0.0},
    "filter_penalties": {"longitudinal": 0.0, "lateral": 0.0},
}


def test_a_module_episode_ends_where_it_stops_applying():
    near = {"percept": "distance_to_stop_line", "below": 150}
    module = scripted("stop", 3, near, exits=True)
    module.learn(obs(line=100), 3, INFO, obs(line=80), False, False)  # still applies: not terminal
    module.learn(obs(line=100), 3, INFO, obs(line=160), False, True)  # left its zone: terminal
    assert [t[4] for t in module.learner.observed] == [False, True]
    continuing = scripted("stop", 3, near, exits=False)
    continuing.learn(obs(line=100), 3, INFO, obs(line=160), False, False)
    assert continuing.learner.observed[0][4] is False


def test_most_cautious_arbitration_runs_the_lowest_applicable_acceleration():
    near = {"percept": "distance_to_stop_line", "below": 150}
    stop = scripted("stop", 3, near)  # 0 ft/s^2
    follow = scripted("follow", 1, {"percept": "gap_ahead", "below": 100})  # -10 ft/s^2
    free = scripted("free", 5)  # +10 ft/s^2
    arbiter = Arbiter([stop, follow, free], lateral=False, arbitration="most_cautious")
    d = arbiter.decide(obs(line=100, gap=50), lambda i, m: m.command(obs())[0])
    assert (d.action, d.commands["longitudinal"], d.winners["longitudinal"], d.suppressed) == (1, -10.0, 1, [0, 2])
    d = arbiter.decide(obs(line=100, gap=300), lambda i, m: m.command(obs())[0])
    assert (d.commands["longitudinal"], d.winners["longitudinal"], d.suppressed) == (0.0, 0, [2])
    tie = Arbiter([scripted("a", 3), scripted("b", 3)], lateral=False, arbitration="most_cautious")
    assert tie.decide(obs(), lambda i, m: m.command(obs())[0]).winners["longitudinal"] == 0  # ties: the higher
    with pytest.raises(ValueError, match="arbitration must be one of priority, most_cautious, got 'vote'"):
        Arbiter([free], lateral=False, arbitration="vote")


def stack_on_accel(**agent):
    env = gym.make("pharos-accel-v0")
    layer = {"name": "free", "type": "icarus", "channel": "longitudinal", "percepts": ["speed", "gap_ahead"]}
    config = {"discretizer": {"speed": [0, 130], "gap_ahead": [0, 501]}, "layers": [layer], **agent}
    return SubsumptionStack(env, config, seed=0)


def test_per_module_learner_settings_reach_the_modules_icarus():
    layer = {
        "name": "free",
        "type": "icarus",
        "channel": "longitudinal",
        "percepts": ["speed", "gap_ahead"],
        "learner": {
            "alpha": 0.5,
            "initial_q": -1.0,
            "untried_actions": "avoid",
            "model": "counts",
            "learning_rate_schedule": "one_over_n",
            "planning": "none",
        },
    }
    stack = SubsumptionStack(
        gym.make("pharos-accel-v0"),
        {"discretizer": {"speed": [0, 130], "gap_ahead": [0, 501]}, "layers": [layer]},
        seed=0,
    )
    icarus = stack.module("free").learner
    assert np.all(icarus.q_table.to_array() == -1.0)  # one state x 7 actions, every value initial_q
    assert (icarus.untried_actions, icarus.world_model.kind, icarus.learning_rate_schedule) == (
        "avoid",
        "counts",
        "one_over_n",
    )
    # One terminal step with reward 2 and alpha 1/n (n = 1, so 1): Q = -1 + 1 x (2 - (-1)) = 2.
    view = stack.module("free").view
    x = np.array([40.0, 100.0], np.float32)
    icarus.observe(view.select(np.array([40, 100], np.float32)), 4, 2.0, x, True, False)
    assert icarus.q_table.to_array()[0].tolist() == [-1.0, -1.0, -1.0, -1.0, 2.0, -1.0, -1.0]


def test_learner_defaults_and_stack_defaults_are_unchanged():
    config = StackConfig()
    assert (config.arbitration, config.learning) == ("priority", "winner")
    assert all(layer.terminal_on_exit is False for layer in config.layers)
    dumped = [layer.learner.model_dump() for layer in config.layers]
    assert [(d["initial_q"], d["untried_actions"], d["model"], d["learning_rate_schedule"]) for d in dumped] == [
        (0.0, "value", "deterministic", "constant")
    ] * len(DEFAULT_LAYERS)


def test_every_applicable_module_learns_the_command_that_ran():
    close = {
        "name": "close",
        "type": "icarus",
        "channel": "longitudinal",
        "percepts": ["speed", "gap_ahead"],
        "applicability": {"percept": "gap_ahead", "below": 100},
    }
    free = {"name": "free", "type": "icarus", "channel": "longitudinal", "percepts": ["speed", "gap_ahead"]}
    bins = {"speed": [0, 130], "gap_ahead": [0, 100, 501]}
    for learning in ("winner", "all_applicable"):
        stack = SubsumptionStack(
            gym.make("pharos-accel-v0"), {"discretizer": bins, "layers": [close, free], "learning": learning}, seed=0
        )
        stack.learn(400)
        drove_close, drove_free = stack.wins
        assert drove_close > 0 and drove_close + drove_free == 400 and stack.suppressions == [0, drove_close]
        # free always applies: it learns the steps it drove, and with all_applicable also those it was suppressed
        learned = stack.module("free").learner.num_timesteps
        assert learned == (drove_free if learning == "winner" else 400)
        assert stack.module("close").learner.num_timesteps == drove_close


def test_bad_arbitration_names_the_key():
    with pytest.raises(ConfigError, match=r"agent\.arbitration"):
        validate_model(StackConfig, {"arbitration": "vote"}, prefix="agent")


def test_the_street_stack_file_builds_and_its_modules_apply_where_documented():
    data = load_yaml_file(ROOT / "configs" / "street_stack_v0.yaml")
    env = gym.make(data["env"]["id"], config=data["env"]["config"])
    agent = {k: v for k, v in data["agent"].items() if k != "algorithm"}
    stack = SubsumptionStack(env, agent, seed=0)
    assert [m.name for m in stack.modules] == ["stop_line", "stop_sign", "car_following", "acceleration"]
    names = env.unwrapped.percept_names
    at = {n: i for i, n in enumerate(names)}

    def full(**values):
        row = np.zeros(len(names), np.float32)
        row[at["gap_ahead"]] = row[at["distance_to_stop_line"]] = 500
        for k, v in values.items():
            row[at[k]] = v
        return row

    stop_line, stop_sign, follow, _ = stack.modules
    # red light 60 ft ahead at 40 ft/s: the stop needs 40 ft, possible; at 44 ft/s 48.4 ft, so 45 ft is too late
    assert stop_line.applies(full(speed=40, distance_to_stop_line=60, light_state=3, stop_line_kind=1))
    assert not stop_line.applies(full(speed=44, distance_to_stop_line=45, light_state=3, stop_line_kind=1))
    assert not stop_line.applies(full(speed=40, distance_to_stop_line=60, light_state=1, stop_line_kind=1))
    assert stop_sign.applies(full(speed=40, distance_to_stop_line=100, stop_line_kind=2))
    assert follow.applies(full(gap_ahead=150, closing_speed=0)) and not follow.applies(
        full(gap_ahead=150, closing_speed=-5)
    )
    assert follow.applies(full(gap_ahead=40, closing_speed=-5))
    assert stop_line.terminal_on_exit and not stack.modules[-1].terminal_on_exit
    assert stack.module("stop_line").reward.config.progress == 0.0


def test_the_v1_street_stack_file_builds_on_v1_and_reads_the_stopping_margin():
    data = load_yaml_file(ROOT / "configs" / "street_stack_v1.yaml")
    env = gym.make(data["env"]["id"], config=data["env"]["config"])
    stack = SubsumptionStack(env, {k: v for k, v in data["agent"].items() if k != "algorithm"}, seed=0)
    names = env.unwrapped.percept_names
    at = {n: i for i, n in enumerate(names)}
    row = np.zeros(len(names), np.float32)
    row[at["distance_to_stop_line"]], row[at["light_state"]], row[at["gap_ahead"]] = 60, 3, 500
    stop_line = stack.module("stop_line")
    for margin, applies in ((0.0, True), (-0.5, False), (12.0, True)):
        row[at["stopping_margin_ft"]] = margin
        assert stop_line.applies(row) is applies
    # its reward: -5 per committed violation, nothing for the crossing itself (v1 charges it earlier)
    info = {
        "rewards": {
            "progress": 20.0,
            "speed_limit": 0.0,
            "collision": 0.0,
            "violation": 1.0,
            "violation_committed": 1.0,
        },
        "filter_penalties": {"longitudinal": 0.0, "lateral": 0.0},
    }
    assert stop_line.reward(info) == -5.0
    assert stack.module("acceleration").reward(info) == pytest.approx(0.01 * 20 - 0.01 - 5.0)
