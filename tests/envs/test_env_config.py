"""Config errors: unknown keys (nested too) and out-of-range values raise ValueError naming the key."""

import re
import typing

import gymnasium as gym
import numpy as np
import pytest
from pydantic import BaseModel

import envs  # noqa: F401
from icarus_common.errors import bare_annotation, is_number


def error(env_id, config):
    with pytest.raises(ValueError) as excinfo:
        gym.make(env_id, config=config)
    return str(excinfo.value)


def test_unknown_key_with_suggestion():
    assert error("pharos-accel-v0", {"speed_limt_ftps": 60}) == (
        "speed_limt_ftps is an unknown key; did you mean 'speed_limit_ftps'?"
    )


def test_unknown_nested_key_with_suggestion():
    assert error("pharos-multilane-v0", {"zombies": {"cuont": 3}}) == (
        "zombies.cuont is an unknown key; did you mean 'count'?"
    )


def test_a_key_that_is_not_a_string_is_an_unknown_key():
    assert error("pharos-accel-v0", {1: 2}).startswith("1 is an unknown key; allowed keys: simulation_frequency, ")
    assert error("pharos-accel-v0", {"zombies": {3: 1}}).startswith(
        "zombies.3 is an unknown key; allowed keys: count, first_position_ft, "
    )


def test_unknown_key_without_close_match_lists_valid_keys():
    message = error("pharos-accel-v0", {"observation": {"type": "Kinematics"}})
    assert message.startswith("observation is an unknown key; allowed keys: simulation_frequency, policy_frequency, ")
    assert "lanes_count" in error("pharos-accel-v0", {"lanes_count": 2})  # multi-lane only key


@pytest.mark.parametrize(
    "config, message",
    [
        ({"speed_limit_ftps": -5}, "speed_limit_ftps must be in [7.33333, 131.234], got -5"),
        ({"zombies": {"count": -1}}, "zombies.count must be an integer in [0, 1000], got -1"),
        ({"zombies": {"count": 2.5}}, "zombies.count must be an integer in [0, 1000], got 2.5"),
        (
            {"zombies": {"desired_speeds_ftps": []}},
            "zombies.desired_speeds_ftps must be a non-empty list of numbers, each in (0, 131.234], got []",
        ),
        (
            {"zombies": {"desired_speeds_ftps": [50, 0]}},
            "zombies.desired_speeds_ftps.1 must be in (0, 131.234], got 0",
        ),
        ({"zombies": "none"}, "zombies must be a mapping, got 'none'"),
        ({"progress_reward": -1.0}, "progress_reward must be in [0, 1000000], got -1.0"),
        ({"speed_limit_reward": 1.0}, "speed_limit_reward must be in [-1000000, 0], got 1.0"),
        ({"collision_reward": True}, "collision_reward must be a finite number in [-1000000, 0], got True"),
        (
            {"top_speed_ftps": 60.0},
            "top_speed_ftps (60.0) must be above 'speed_limit_ftps' (66.0): the robot can break the limit",
        ),
        (
            {"policy_frequency": 3},
            "policy_frequency (3) must divide 'simulation_frequency' (10) a whole number of times",
        ),
        (
            {"percepts": ["gap_ahead", "speed"]},
            "percepts must start with 'speed', 'gap_ahead', got ['gap_ahead', 'speed']",
        ),
        (
            {"percepts": ["speed", "gap_ahead", "lane_index"]},
            "percepts has an unknown percept 'lane_index' (multi-lane only); "
            "choose from ['speed', 'gap_ahead', 'closing_speed']",
        ),
        (
            {"zombies": {"count": 4}, "segment_length_ft": 3400.0},
            "zombies.spacing_ft: 4 zombies from 400 ft every 1000 ft reach 3400 ft, beyond the 3400 ft segment",
        ),
        ({"zombies": {"first_position_ft": 10.0}}, "zombies.first_position_ft must be in [20, 1000000], got 10.0"),
    ],
)
def test_out_of_range_values(config, message):
    assert error("pharos-accel-v0", config) == message


def test_multilane_specific_values():
    assert error("pharos-multilane-v0", {"lanes_count": 0}) == ("lanes_count must be an integer in [1, 8], got 0")
    assert error("pharos-multilane-v0", {"initial_lane": 3}) == ("initial_lane (3) must be below lanes_count (3)")
    assert error("pharos-multilane-v0", {"percepts": ["speed", "gap_ahead", "gap_ahead"]}) == (
        "percepts lists a percept twice: ['speed', 'gap_ahead', 'gap_ahead']"
    )


def test_nested_config_is_merged_key_by_key():
    env = gym.make("pharos-accel-v0", config={"zombies": {"count": 1}})
    zombies = env.unwrapped.config["zombies"]
    assert zombies["count"] == 1 and zombies["desired_speeds_ftps"] == [80.0, 90.0]
    assert zombies["first_position_ft"] == 400.0


def test_reset_options_config_is_validated_and_applied():
    env = gym.make("pharos-accel-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=re.escape("did you mean 'sensor_range_ft'?")):
        env.reset(options={"config": {"sensor_rang_ft": 100.0}})
    obs, _ = env.reset(options={"config": {"sensor_range_ft": 100.0}})
    assert env.observation_space.high[1] == 100.0 and obs[1] == 100.0


def test_default_configs_are_valid_and_documented_defaults_hold():
    for env_id in ("pharos-accel-v0", "pharos-multilane-v0"):
        cls = type(gym.make(env_id).unwrapped)
        config = cls.default_config()
        cls.check_config(config)
        assert (config["simulation_frequency"], config["policy_frequency"]) == (10, 2)
        assert (config["segment_length_ft"], config["speed_limit_ftps"], config["top_speed_ftps"]) == (
            3500.0,
            66.0,
            120.0,
        )
        assert (config["progress_reward"], config["speed_limit_reward"], config["collision_reward"]) == (
            0.01,
            -2.0,
            -10.0,
        )


# ---------------------------------------------------------------- every number finite, every input quoted short
ENV_IDS = ("pharos-accel-v0", "pharos-multilane-v0")


def config_models():
    """(env id, its config model) of every registered Pharos/R task."""
    return [(env_id, gym.spec(env_id).make().unwrapped.config_model) for env_id in ENV_IDS]


def fields(model, prefix=""):
    """(dotted key, field) of a model, nested models descended into."""
    for name, field in model.model_fields.items():
        if isinstance(field.annotation, type) and issubclass(field.annotation, BaseModel):
            yield from fields(field.annotation, f"{prefix}{name}.")
        else:
            yield prefix + name, field


def number_keys(kind):
    """(env id, key, whether its value is a list of numbers) for every number (or int) field."""
    out = []
    for env_id, model in config_models():
        for key, field in fields(model):
            bare = field.annotation
            listed = typing.get_origin(bare) is list
            item = typing.get_args(bare)[0] if listed else bare
            if (kind == "number" and is_number(item)) or (kind == "int" and bare_annotation(item) is int):
                out.append((env_id, key, listed))
    return out


def nested(key, value):
    """{"a": {"b": value}} for "a.b"."""
    for part in reversed(key.split(".")):
        value = {part: value}
    return value


def with_item(env_id, key, value):
    """The default list of ``key`` with its first item replaced by ``value``."""
    default = type(gym.make(env_id).unwrapped).default_config()
    for part in key.split("."):
        default = default[part]
    return [value, *default[1:]]


NUMBER_KEYS = number_keys("number")
INT_KEYS = number_keys("int")


def test_the_introspection_finds_the_keys_of_the_issue():
    found = {key for _, key, _ in NUMBER_KEYS}
    assert {
        "max_lap_time_s",
        "scaling",
        "zombies.spacing_ft",
        "progress_reward",
        "policy_frequency",
        "zombies.desired_speeds_ftps",
        "centering_position",
    } <= found
    assert {
        "zombies.count",
        "simulation_frequency",
        "lanes_count",
        "initial_lane",
        "screen_width",
        "screen_height",
    } == {k for _, k, _ in INT_KEYS}


HUGE = 10**5000


@pytest.mark.parametrize("value", [float("nan"), float("inf"), float("-inf")], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("env_id, key, listed", NUMBER_KEYS, ids=[f"{e}:{k}" for e, k, _ in NUMBER_KEYS])
def test_every_number_key_refuses_nan_and_infinities(env_id, key, listed, value):
    # NaN passed every range rule without an upper bound (max_lap_time_s, scaling, zombies.spacing_ft, ...)
    given = with_item(env_id, key, value) if listed else value
    message = error(env_id, nested(key, given))
    named = f"{key}.0" if listed else key
    assert message.startswith(f"{named} must be a finite number") and message.endswith(f", got {value!r}"), message


@pytest.mark.parametrize(
    "env_id, key, listed", NUMBER_KEYS + INT_KEYS, ids=[f"{e}:{k}" for e, k, _ in NUMBER_KEYS + INT_KEYS]
)
def test_a_5000_digit_integer_is_a_short_one_line_error_naming_the_key(env_id, key, listed):
    message = error(env_id, nested(key, with_item(env_id, key, HUGE) if listed else HUGE))
    assert message.startswith(f"{key}.0 must be " if listed else f"{key} must be ") and "\n" not in message
    assert message.endswith("got <an integer of 16610 bits>") and len(message) < 160, message


def test_a_nan_zombie_spacing_is_refused_at_construction():
    # It used to fail at the first step with "cannot convert float NaN to integer".
    assert error("pharos-accel-v0", {"zombies": {"spacing_ft": float("nan")}}) == (
        "zombies.spacing_ft must be a finite number in [20, 1000000], got nan"
    )


def test_a_long_input_is_quoted_cut_to_200_characters():
    message = error("pharos-accel-v0", {"collision_reward": "x" * 10_000})
    assert message == f"collision_reward must be a finite number in [-1000000, 0], got '{'x' * 196}..."
    message = error("pharos-accel-v0", {"percepts": ["speed", "gap_ahead", "y" * 10_000]})
    assert message.startswith("percepts has an unknown percept 'yyy") and len(message) < 200
    message = error("pharos-accel-v0", {"k" * 10_000: 1})
    assert message.startswith(f"{'k' * 77}... is an unknown key; allowed keys: simulation_frequency, ")


# ---------------------------------------------------------------- bounds that keep one step short
@pytest.mark.parametrize(
    "config, message",
    [
        ({"policy_frequency": 1e-300}, "policy_frequency must be in [0.001, 1000], got 1e-300"),
        (
            {"policy_frequency": 0.005},
            "policy_frequency (0.005) gives 2000 physics frames per decision "
            "at 'simulation_frequency' (10); at most 1000 keep one step short",
        ),
        ({"simulation_frequency": 1001}, "simulation_frequency must be an integer in [1, 1000], got 1001"),
        ({"max_lap_time_s": 3601.0}, "max_lap_time_s must be in (0, 3600], got 3601.0"),
        ({"segment_length_ft": 2e6}, "segment_length_ft must be in [100, 1000000], got 2000000.0"),
        ({"zombies": {"count": 1001}}, "zombies.count must be an integer in [0, 1000], got 1001"),
        (
            {"segment_length_ft": 1e5, "zombies": {"count": 700, "spacing_ft": 100.0}},
            "zombies.count: 700 zombies at 5 physics frames per decision make 1,226,750 vehicle-pair "
            "updates per step, more than 1,000,000 (about 2 s); use fewer zombies or fewer frames per decision",
        ),
        ({"screen_width": 10_000}, "screen_width must be an integer in [1, 4096], got 10000"),
        ({"screen_height": 0}, "screen_height must be an integer in [1, 4096], got 0"),
        ({"scaling": 1e-9}, "scaling must be in [0.1, 100], got 1e-09"),
    ],
)
def test_work_per_step_is_bounded(config, message):
    assert error("pharos-accel-v0", config) == message


def test_the_work_bound_admits_the_largest_documented_traffic():
    gym.make("pharos-accel-v0", config={"segment_length_ft": 1e5, "zombies": {"count": 631, "spacing_ft": 100.0}})
    gym.make("pharos-accel-v0", config={"simulation_frequency": 1000, "policy_frequency": 1})  # 1000 frames
    gym.make(
        "pharos-accel-v0",
        config={
            "simulation_frequency": 1000,
            "policy_frequency": 1000,
            "segment_length_ft": 1e6,
            "zombies": {"count": 1000, "spacing_ft": 500.0},
        },
    )


# ---------------------------------------------------------------- numpy scalars, bools
def test_numpy_integers_and_floats_are_accepted_and_stored_as_python_numbers():
    config = {
        "zombies": {"count": np.int64(2), "spacing_ft": np.float32(1000.0)},
        "segment_length_ft": np.int64(3500),
        "speed_limit_ftps": np.float64(66.0),
    }
    env = gym.make("pharos-accel-v0", config=config)
    stored = env.unwrapped.config
    assert (type(stored["zombies"]["count"]), type(stored["segment_length_ft"])) == (int, int)
    assert (type(stored["zombies"]["spacing_ft"]), type(stored["speed_limit_ftps"])) == (float, float)
    plain = gym.make("pharos-accel-v0", config={"zombies": {"count": 2}})
    env.action_space.seed(0)
    for env_ in (env, plain):
        env_.reset(seed=3)
    for _ in range(50):
        action = env.action_space.sample()
        a, b = env.step(action), plain.step(action)
        assert a[1:4] == b[1:4] and a[4] == b[4] and (a[0] == b[0]).all()
        if a[2] or a[3]:
            break


@pytest.mark.parametrize(
    "config, message",
    [
        ({"zombies": {"count": True}}, "zombies.count must be an integer in [0, 1000], got True"),
        ({"zombies": {"count": np.float64(2.0)}}, "zombies.count must be an integer in [0, 1000], got np.float64(2.0)"),
        ({"zombies": {"count": np.True_}}, "zombies.count must be an integer in [0, 1000], got np.True_"),
        ({"speed_limit_ftps": True}, "speed_limit_ftps must be a finite number in [7.33333, 131.234], got True"),
        ({"speed_limit_ftps": np.True_}, "speed_limit_ftps must be a finite number in [7.33333, 131.234], got True"),
        ({"speed_limit_ftps": "60"}, "speed_limit_ftps must be a finite number in [7.33333, 131.234], got '60'"),
        ({"zombies": {"lane_changes": 1}}, "zombies.lane_changes must be true or false, got 1"),
        ({"centering_position": [0.5]}, "centering_position must be a list of 2 numbers, each in [0, 1], got [0.5]"),
        ({"centering_position": [0.5, 2]}, "centering_position.1 must be in [0, 1], got 2"),
        ({"percepts": ["speed", 3]}, "percepts.1 must be a string, got 3"),
        ([("speed_limit_ftps", 60)], "config must be a dict, got [('speed_limit_ftps', 60)]"),
    ],
)
def test_wrong_types(config, message):
    assert error("pharos-accel-v0", config) == message


def test_a_direct_edit_of_the_config_dict_is_validated_and_applied_at_reset():
    env = gym.make("pharos-accel-v0")
    env.unwrapped.config["sensor_range_ft"] = 100.0  # highway-env's idiom
    obs, _ = env.reset(seed=0)
    assert env.unwrapped.settings.sensor_range_ft == 100.0 and obs[1] == 100.0
    env.unwrapped.config["zombies"]["count"] = -1
    with pytest.raises(ValueError, match=r"^zombies.count must be an integer in \[0, 1000\], got -1$"):
        env.reset(seed=0)
