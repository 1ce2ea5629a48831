"""Subsumption arbitration, reward routing from info, and what suppressed modules learn (nothing)."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from pydantic import Field

from envs.commands import encode_command
from envs.pharos_env import PharosEnv
from subsumption.applicability import ConditionConfig, compile_condition
from subsumption.arbiter import Arbiter
from subsumption.layers import MODULE_TYPES, LayerConfig, ModuleType, register_module_type
from subsumption.module import Module
from subsumption.module_rewards import ModuleReward, ModuleRewardConfig
from subsumption.percept_view import PerceptView
from subsumption.stack import SubsumptionStack
from subsumption.stack_config import StackConfig

NAMES = (
    "speed",
    "gap_ahead",
    "lane_index",
    "gap_ahead_left",
    "gap_behind_left",
    "gap_ahead_right",
    "gap_behind_right",
    "lane_change_active",
)
SPACE = spaces.Box(low=np.zeros(8, np.float32), high=np.array([120, 500, 2, 500, 500, 500, 500, 1], np.float32))


def obs(speed=50.0, gap=500.0, lane=1.0, left=(500.0, 500.0), right=(500.0, 500.0), active=0.0):
    return np.array([speed, gap, lane, *left, *right, active], dtype=np.float32)


class Scripted:
    """A learner that always commands ``index`` and records every call."""

    def __init__(self, index):
        self.index = index
        self.predicted = 0
        self.observed = []
        self.num_timesteps = 0

    def predict(self, observation, state=None, episode_start=None, deterministic=False):
        self.predicted += 1
        return np.int64(self.index), None

    def observe(self, obs, action, reward, next_obs, terminated, truncated):
        self.observed.append((np.array(obs), int(action), reward, np.array(next_obs), terminated, truncated))
        self.num_timesteps += 1
        return 0


def module(name, channel, index, condition="always", percepts=("speed", "gap_ahead")):
    view = PerceptView(SPACE, NAMES, list(percepts), channel)
    cond = compile_condition(ConditionConfig.model_validate(condition), NAMES)
    return Module(name, "scripted", Scripted(index), view, cond, ModuleReward(), learns=True)


CLOSE = {"percept": "gap_ahead", "below": 200}
CRITICAL = {"percept": "gap_ahead", "below": 25}


def decide(arbiter, observation):
    return arbiter.decide(observation, lambda i, m: m.command(observation)[0])


def test_highest_applicable_module_wins_its_channel_and_suppresses_those_below():
    brake = module("brake", "longitudinal", 0, CRITICAL)  # -20 ft/s^2 when the gap is critical
    accel = module("accel", "longitudinal", 5)  # +10 ft/s^2 always
    lane = module("lane", "lateral", 1, CLOSE)  # left when a car is close ahead
    arbiter = Arbiter([lane, brake, accel])
    d = decide(arbiter, obs(gap=10))
    assert d.action == encode_command(-20, "left") == 7
    assert d.winners == {"longitudinal": 1, "lateral": 0}
    assert d.suppressed == [2]
    assert d.commands == {"longitudinal": -20.0, "lateral": "left"}
    # Only winners are asked for a command: the suppressed accelerator was not.
    assert (brake.learner.predicted, accel.learner.predicted, lane.learner.predicted) == (1, 0, 1)

    d = decide(arbiter, obs(gap=100))  # brake not applicable: accel wins
    assert d.action == encode_command(10, "left") == 12
    assert d.winners == {"longitudinal": 2, "lateral": 0} and d.suppressed == []


def test_unclaimed_channels_get_the_documented_defaults():
    accel = module("accel", "longitudinal", 6, CLOSE)  # +20, only when a car is close
    lane = module("lane", "lateral", 2, CLOSE)  # right, only when a car is close
    arbiter = Arbiter([lane, accel])
    d = decide(arbiter, obs(gap=300))
    assert d.winners == {"longitudinal": None, "lateral": None}
    assert d.action == encode_command(0.0, "keep") == 3  # hold speed, keep the lane
    assert (accel.learner.predicted, lane.learner.predicted) == (0, 0)
    # Configured defaults replace them.
    d = decide(Arbiter([lane, accel], {"longitudinal": -5.0, "lateral": "left"}), obs(gap=300))
    assert d.action == encode_command(-5.0, "left") == 9
    # The boundary: 200 is not "below 200".
    assert decide(arbiter, obs(gap=200)).winners == {"longitudinal": None, "lateral": None}
    assert decide(arbiter, obs(gap=199.5)).action == encode_command(20, "right") == 20


def test_one_lane_arbiter_refuses_lateral_layers_and_encodes_seven_commands():
    accel = module("accel", "longitudinal", 4)
    assert decide(Arbiter([accel], lateral=False), obs()).action == 4  # Discrete(7): index of +5
    with pytest.raises(ValueError, match="drives the lateral channel"):
        Arbiter([module("lane", "lateral", 1), accel], lateral=False)


@pytest.mark.parametrize(
    "condition, values, expected",
    [
        ({"all": [CLOSE, {"percept": "speed", "above": 30}]}, {"gap": 100, "speed": 31}, True),
        ({"all": [CLOSE, {"percept": "speed", "above": 30}]}, {"gap": 100, "speed": 30}, False),
        ({"any": [CRITICAL, {"percept": "lane_change_active", "above": 0.5}]}, {"gap": 300, "active": 1.0}, True),
        ({"any": [CRITICAL, {"percept": "lane_change_active", "above": 0.5}]}, {"gap": 300, "active": 0.0}, False),
        ({"percept": "gap_ahead", "above": 25, "below": 200}, {"gap": 25}, False),
        ({"percept": "gap_ahead", "above": 25, "below": 200}, {"gap": 26}, True),
    ],
)
def test_applicability_conditions(condition, values, expected):
    cond = compile_condition(ConditionConfig.model_validate(condition), NAMES)
    assert cond(obs(**values)) is expected


def test_module_reward_is_computed_from_the_info_terms():
    info = {
        "rewards": {"progress": 30.0, "speed_limit": 0.5, "collision": 1.0},
        "filter_penalties": {"longitudinal": -1.0, "lateral": -2.0},
    }
    # default: the env's own step reward
    assert ModuleReward()(info) == pytest.approx(0.3 - 2 * 0.5 - 10.0 - 1.0 - 2.0, abs=1e-12)
    lateral = ModuleReward(ModuleRewardConfig(speed_limit=0, longitudinal_filter=0, constant=-0.33))
    assert lateral(info) == pytest.approx(0.3 - 10.0 - 2.0 - 0.33, abs=1e-12)
    with pytest.raises(ValueError, match=r"info\['filter_penalties'\]\['lateral'\] is missing"):
        lateral({"rewards": info["rewards"]})


def test_default_rewards_follow_the_envs_default_weights():
    env_config = PharosEnv.default_config()
    default = ModuleRewardConfig()
    weights = (env_config["progress_reward"], env_config["speed_limit_reward"], env_config["collision_reward"])
    assert (default.progress, default.speed_limit, default.collision) == weights
    acceleration = StackConfig().layers[1].reward  # the default stack's acceleration module
    assert (acceleration.progress, acceleration.speed_limit, acceleration.collision) == weights


# A stack on a scripted env, with a module type registered by the test (config, not code, adds it).
class RecorderLayerConfig(LayerConfig):
    type: str = "recorder"
    command: int = Field(0, ge=0, description="the index it always commands")
    reward: ModuleRewardConfig = ModuleRewardConfig()


@pytest.fixture
def recorder_type():
    register_module_type(
        ModuleType(
            "recorder", RecorderLayerConfig, lambda layer, view, seed, bins: Scripted(layer.command), learns=True
        )
    )
    yield
    MODULE_TYPES.pop("recorder")


class ScriptedEnv(gym.Env):
    """Returns the scripted (observation, terminated, info) of each step; records the actions."""

    def __init__(self, start, script):
        self.observation_space = SPACE
        self.action_space = spaces.Discrete(21)
        self.start, self.script, self.actions = start, list(script), []

    @property
    def percept_names(self):
        return NAMES

    def reset(self, *, seed=None, options=None):
        return self.start, {}

    def step(self, action):
        self.actions.append(int(action))
        observation, terminated, info = self.script[len(self.actions) - 1]
        return observation, 0.0, terminated, False, info


def info(progress, speed_limit=0.0, collision=0.0, longitudinal=0.0, lateral=0.0):
    return {
        "rewards": {"progress": progress, "speed_limit": speed_limit, "collision": collision},
        "filter_penalties": {"longitudinal": longitudinal, "lateral": lateral},
    }


LAYERS = [
    {
        "name": "lane",
        "type": "recorder",
        "channel": "lateral",
        "command": 1,
        "percepts": ["gap_ahead", "gap_ahead_left"],
        "applicability": CLOSE,
        "reward": {
            "progress": 0.01,
            "speed_limit": 0,
            "collision": -10,
            "longitudinal_filter": 0,
            "lateral_filter": 1,
            "constant": -0.33,
        },
    },
    {
        "name": "accel",
        "type": "recorder",
        "channel": "longitudinal",
        "command": 5,
        "percepts": ["speed", "gap_ahead"],
        "reward": {
            "progress": 0.01,
            "speed_limit": -1,
            "collision": -10,
            "longitudinal_filter": 1,
            "lateral_filter": 0,
        },
    },
]


def test_each_winner_learns_its_own_reward_and_a_module_not_in_control_learns_nothing(recorder_type):
    o0, o1, o2 = obs(speed=40, gap=100, left=(300, 80)), obs(speed=45, gap=350), obs(speed=50, gap=150)
    script = [
        (o1, False, info(20.0, lateral=-1.0)),  # step 1: both modules drove
        (o2, False, info(22.5, speed_limit=0.5)),  # step 2: gap 350, lane change not applicable
        (o0, True, info(25.0, collision=1.0, longitudinal=-1.0)),
    ]  # step 3: both, a crash
    env = ScriptedEnv(o0, script)
    stack = SubsumptionStack(env, {"layers": LAYERS, "discretizer": None}, seed=0)
    stack.learn(3)
    assert env.actions == [encode_command(10, "left"), encode_command(10, "keep"), encode_command(10, "left")]
    lane, accel = stack.module("lane").learner, stack.module("accel").learner
    # The lane-change module: steps 1 and 3 only, its percepts only, its own reward.
    assert [(o.tolist(), a, n.tolist(), t) for o, a, _, n, t, _ in lane.observed] == [
        ([100, 300], 1, [350, 500], False),
        ([150, 500], 1, [100, 300], True),
    ]
    assert [r for _, _, r, *_ in lane.observed] == pytest.approx([0.2 - 1.0 - 0.33, 0.25 - 10.0 - 0.33], abs=1e-12)
    # The acceleration module: every step, the longitudinal terms.
    assert [a for _, a, *_ in accel.observed] == [5, 5, 5]
    assert [r for _, _, r, *_ in accel.observed] == pytest.approx([0.2, 0.225 - 0.5, 0.25 - 10.0 - 1.0], abs=1e-12)
    assert stack.wins == [2, 3] and stack.suppressions == [0, 0]


SAFETY_STACK = {
    "layers": [
        {"name": "safety", "type": "safety_brake", "applicability": CRITICAL},
        {
            "name": "acceleration",
            "type": "icarus",
            "channel": "longitudinal",
            "percepts": ["speed", "gap_ahead"],
            "learner": {"alpha": 0.5},
        },
    ],
}


def test_an_icarus_module_learns_nothing_on_the_steps_it_was_suppressed():
    o_critical, o_free = obs(speed=50, gap=10), obs(speed=45, gap=300)
    script = [(o_free, False, info(20.0)), (o_critical, False, info(24.0)), (o_free, False, info(21.0))]
    env = ScriptedEnv(o_critical, script)
    stack = SubsumptionStack(env, SAFETY_STACK, seed=0)
    learner = stack.module("acceleration").learner
    critical_state = learner.interface.state(o_critical[:2])
    free_state = learner.interface.state(o_free[:2])
    stack.learn(3)
    # Steps 1 and 3 start critical: the safety layer brakes and suppresses the module; step 2 is its own.
    assert env.actions[0] == encode_command(-20, "keep")
    assert stack.wins == [2, 1] and stack.suppressions == [0, 2]
    assert learner.num_timesteps == 1
    assert not learner.world_model.known[critical_state]  # never recorded from the critical state
    assert learner.world_model.known[free_state]
    assert all(q == 0.0 for q in learner.q_table.row(critical_state))
