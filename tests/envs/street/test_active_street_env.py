"""pharos-street-active-v0: requests as actions on pharos-street-v0's streets, traffic, rules and rewards."""

import json
import re
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import envs  # noqa: F401
from baselines.rule_based import RuleBasedDriver
from envs.active_perception import TOO_MANY_REQUESTS
from envs.sensors import NONE_READING
from envs.units import FT_PER_M
from icarus.active_agent import ActiveIcarus
from icarus.interface import default_discretizer_of
from lab.cli import main
from lab.experiments.active_perception.report import STREET_SITUATIONS, looking
from lab.experiments.comparison import load_compare_config

ENV_ID = "pharos-street-active-v0"
INTERSECTIONS = {"road": {"preset": "intersections"}}
FRONT_FT = 2.5 * FT_PER_M  # highway-env's car is 5 m long: front bumper 8.2 ft ahead of its centre
LIGHT_AHEAD = [  # a light 200 ft from the start: green 0-10 s, yellow 10-14 s, red 14-34 s
    {"type": "straight", "length_ft": 200},
    {"type": "signal", "green_s": 10, "yellow_s": 4, "red_s": 20},
]
RED_AHEAD = [  # red from the start (offset 14 s: the cycle's red begins there) for 20 s, 100 ft ahead
    {"type": "straight", "length_ft": 100},
    {"type": "signal", "green_s": 10, "yellow_s": 4, "red_s": 20, "offset_s": 14},
]
NO_TRAFFIC = {"traffic": None, "zombies": {"count": 0}}


def make(**config):
    return gym.make(ENV_ID, config=config)


def seen(env, obs) -> dict[str, float]:
    return dict(zip(env.unwrapped.percept_names, obs.tolist()))


def test_actions_are_the_seven_accelerations_then_one_request_per_sensor():
    env = make(**INTERSECTIONS)
    u = env.unwrapped
    assert env.action_space == gym.spaces.Discrete(7 + 2)
    assert u.sensor_names == ("ahead_own_lane", "next_light")  # signals only: no bend, no speed sign
    assert u.request_action("ahead_own_lane") == 7 and u.request_action("next_light") == 8
    assert u.perceptual_actions == (7, 8) and u.encode_command(20) == 6  # as pharos-street-v0
    assert u.request_percepts[8] == ("distance_to_stop_line", "stop_line_kind", "light_state", "light_time")
    assert u.percept_names == (
        "speed",
        "gap_ahead",
        "closing_speed",
        "distance_to_stop_line",
        "stop_line_kind",
        "light_state",
        "light_time",
        "requests_made",
    )
    mixed = make().unwrapped  # the default road (mixed) has every feature: all four street sensors
    assert mixed.sensor_names == ("ahead_own_lane", "next_light", "next_bend", "speed_limit")
    assert mixed.action_space == gym.spaces.Discrete(11)


def test_a_next_light_request_reads_what_pharos_street_v0_perceives():
    config = {"road": {"segments": LIGHT_AHEAD}, **NO_TRAFFIC}
    env = make(**config)
    obs, _ = env.reset(seed=0)
    start = seen(env, obs)
    assert start["speed"] == 0.0 and start["requests_made"] == 0.0
    assert all(start[p] == NONE_READING for p in env.unwrapped.percept_names[1:-1])
    obs, reward, _, _, info = env.step(env.unwrapped.request_action("next_light"))
    look = seen(env, obs)
    # hand-computed: the line at 200 ft, the front bumper at 8.2 ft; a light (1), green (1) for 0 s
    assert look["distance_to_stop_line"] == pytest.approx(200 - FRONT_FT, abs=1e-4)
    assert (look["stop_line_kind"], look["light_state"], look["light_time"]) == (1.0, 1.0, 0.0)
    assert look["gap_ahead"] == look["closing_speed"] == NONE_READING  # not requested
    assert look["requests_made"] == 1.0 and reward == pytest.approx(-0.01)
    assert info["request"] == "next_light" and info["rewards"]["request"] == 1.0 and info["lap_time_s"] == 0.0
    json.dumps(info)
    # later, on yellow: the active reading equals the passive percepts at that moment, driven alike
    passive = gym.make("pharos-street-v0", config=config)
    passive.reset(seed=0)
    env.step(3)  # the command ends the decision (0 ft/s^2 at rest)
    passive.step(3)
    for command in [4, 4] + [3] * 19:  # +5 ft/s^2 for 1 s (5 ft/s, 2.5 ft), then 9.5 s at 5 ft/s
        p_obs = passive.step(command)[0]
        env.step(command)
    truth = seen(passive, p_obs)
    obs, *_ = env.step(env.unwrapped.request_action("next_light"))
    look = seen(env, obs)
    for name in ("distance_to_stop_line", "stop_line_kind", "light_state", "light_time"):
        assert look[name] == truth[name], name
    # at 0.5 + 1 + 9.5 = 11 s, 2.5 + 5 x 9.5 ft travelled; green 10 s, so yellow since 1 s
    assert look["distance_to_stop_line"] == pytest.approx(200 - FRONT_FT - 2.5 - 47.5, abs=1e-4)
    assert look["light_state"] == 2.0 and look["light_time"] == pytest.approx(1.0)
    obs, *_rest, info = env.step(3)
    assert all(v == NONE_READING for v in list(seen(env, obs).values())[1:-1])  # the command cleared it
    assert info["requests"] == ["next_light"] and info["decision_requests"] == 1


def test_a_lap_driven_by_the_same_commands_is_pharos_street_v0s_lap():
    passive, active = gym.make("pharos-street-v0", config=INTERSECTIONS), make(**INTERSECTIONS)
    _, p_info = passive.reset(seed=11)
    _, a_info = active.reset(seed=11)
    assert a_info["street"] == p_info["street"] and a_info["traffic"] == p_info["traffic"]
    u = active.unwrapped
    rng = np.random.default_rng(1)
    steps, stopped = 0, False
    expert = RuleBasedDriver(passive)  # the commands: the expert's on pharos-street-v0, so the lap ends at the end
    while True:
        command = int(expert.action_for(passive))
        for sensor in rng.choice(["ahead_own_lane", "next_light"], size=int(rng.integers(3))):
            active.step(u.request_action(str(sensor)))
        _, p_reward, p_term, p_trunc, p_info = passive.step(command)
        _, a_reward, a_term, a_trunc, a_info = active.step(command)
        assert (a_reward, a_term, a_trunc) == (p_reward, p_term, p_trunc)
        for key in ("position_ft", "speed_ftps", "lap_time_s", "rewards", "violations", "filtered"):
            if key == "rewards":
                assert {k: v for k, v in a_info[key].items() if k != "request"} == p_info[key]
            else:
                assert a_info[key] == p_info[key], key
        steps += 1
        stopped = stopped or (p_info["position_ft"] > 100 and p_info["speed_ftps"] == 0.0)
        if p_term or p_trunc:
            break
    assert p_trunc and p_info["position_ft"] >= 3500 and steps > 100  # a whole lap, to the road's end
    assert stopped, "the expert never waited at a light on this street: pick a seed where it does"


def test_a_request_beyond_max_requests_is_filtered_with_the_immediate_penalty():
    env = make(road={"segments": LIGHT_AHEAD}, active_perception={"max_requests": 1, "excess_request_reward": -2.0})
    env.reset(seed=0)
    env.step(6)  # +20 ft/s^2 for 0.5 s: 10 ft/s, 2.5 ft
    env.step(env.unwrapped.request_action("next_light"))
    obs, reward, _, _, info = env.step(env.unwrapped.request_action("ahead_own_lane"))
    assert info["filtered"] == [TOO_MANY_REQUESTS] and info["immediate_penalty"] == -2.0
    assert info["acceleration_ftps2"] == 0.0 and info["lap_time_s"] == 1.0 and obs[-1] == 0.0
    assert info["requests"] == ["next_light"] and info["violations"] == 0
    # held at 10 ft/s for 0.5 s: penalty + progress 0.01 x 5 ft + time -0.02 x 0.5 s
    assert reward == pytest.approx(-2.0 + 0.05 - 0.01)
    assert env.unwrapped.get_available_actions() == [0, 1, 2, 3, 4, 5, 6, 7, 8]  # a new decision: room to look


def test_no_request_is_available_once_the_subcycle_is_full():
    env = make(road={"segments": LIGHT_AHEAD}, active_perception={"max_requests": 1})
    env.reset(seed=0)
    assert env.unwrapped.get_available_actions() == [3, 4, 5, 6, 7, 8]  # at rest: no braking (filtered)
    env.step(8)
    assert env.unwrapped.get_available_actions() == [3, 4, 5, 6]


def test_running_a_red_light_is_still_a_violation():
    env = make(road={"segments": RED_AHEAD}, **NO_TRAFFIC)
    env.reset(seed=0)
    u = env.unwrapped
    violations = []
    for _ in range(7):  # look, then full throttle: the front bumper at 8.2 + 10 t^2 ft passes 100 ft at 3.03 s
        env.step(u.request_action("next_light"))
        _, reward, terminated, _, info = env.step(6)
        violations.append(info["violations"])
    assert violations == [0, 0, 0, 0, 0, 0, 1] and not terminated  # no cross traffic: a violation, no crash
    assert info["violation_events"][0]["kind"] == "red_light" and info["rewards"]["violation"] == 1.0
    # 90 -> 122.5 ft, above the 44 ft/s limit all 0.5 s: progress, limit, time, violation -5
    assert reward == pytest.approx(0.01 * 32.5 - 2.0 * 0.5 - 0.02 * 0.5 - 5.0)


def test_a_violation_during_a_timed_request_counts_in_that_request():
    env = make(road={"segments": RED_AHEAD}, active_perception={"request_time_s": 0.5}, **NO_TRAFFIC)
    env.reset(seed=0)
    u = env.unwrapped
    for _ in range(4):  # 2 s at +20 ft/s^2: 40 ft/s, 40 ft travelled
        env.step(6)
    # only looking now, 0.5 s a look: the +20 ft/s^2 command holds; the front bumper (8.2 ft ahead) is
    # at 70.7 ft, then 98.2 ft (before the line at 100 ft), then 130.7 ft: past it on red
    violations = [env.step(u.request_action("next_light"))[4]["violations"] for _ in range(2)]
    _, reward, terminated, _, info = env.step(u.request_action("next_light"))
    assert violations == [0, 0] and info["violations"] == 1 and not terminated
    assert info["position_ft"] == pytest.approx(122.5) and info["lap_time_s"] == pytest.approx(3.5)
    terms = info["rewards"]
    assert (terms["violation"], terms["progress"], terms["speed_limit"], terms["time"]) == pytest.approx(
        (1.0, 32.5, 0.5, 0.5)
    )
    # cost -0.01, progress 0.01 x 32.5, above 44 ft/s for 0.5 s at -2 per s, time -0.02 x 0.5, violation -5
    assert reward == pytest.approx(-0.01 + 0.325 - 1.0 - 0.01 - 5.0)
    _, _, _, _, info = env.step(3)  # the next command does not count it again
    assert info["violations"] == 1 and info["rewards"]["violation"] == 0.0


def test_lane_side_sensors_read_none_on_the_one_lane_street():
    env = make(road={"segments": LIGHT_AHEAD}, active_perception={"sensors": ["ahead_left", "next_bend"]})
    env.reset(seed=0)
    u = env.unwrapped
    obs, *_ = env.step(u.request_action("ahead_left"))
    assert seen(env, obs)["gap_ahead_left"] == NONE_READING
    obs, *_ = env.step(u.request_action("next_bend"))
    # the street's "no bend in range" (pharos-street-v0's reading), not "none": the sensor exists
    assert seen(env, obs)["distance_to_bend"] == 500.0 and seen(env, obs)["bend_advisory_speed"] == 120.0


def test_default_bins_are_the_passive_street_bins_with_a_none_bin_first():
    bins = default_discretizer_of(make(**INTERSECTIONS))
    assert list(bins) == ["speed", "gap_ahead", "distance_to_stop_line", "stop_line_kind", "light_state", "light_time"]
    assert bins["gap_ahead"] == [NONE_READING, 0.0, 25.0, 50.0, 100.0, 200.0, 499.9, 501.0]
    assert bins["light_state"] == [NONE_READING, -0.5, 0.5, 1.5, 2.5, 3.5]
    assert bins["speed"][0] == -0.1  # proprioception: no "none" bin


@pytest.mark.parametrize(
    "config, message",
    [
        (
            {"active_perception": {"max_requests": 33}},
            re.escape("active_perception.max_requests must be an integer in [0, 32], got 33"),
        ),
        (
            {"active_perception": {"sensors": ["radar"]}},
            re.escape(
                "active_perception.sensors has an unknown sensor 'radar'; choose from ['ahead_own_lane', "
                "'ahead_left', 'behind_left', 'ahead_right', 'behind_right', 'next_light', 'next_bend', 'speed_limit']"
            ),
        ),
        ({"active_perception": {"sensors": ["next_light", "next_light"]}}, "lists a sensor twice"),
        ({"active_perception": {"request_time_s": 0.05}}, "must be a whole number of physics frames"),
        ({"percepts": ["speed", "gap_ahead"]}, "percepts is not used by pharos-street-active-v0"),
    ],
)
def test_bad_config_is_one_line_naming_the_key(config, message):
    with pytest.raises(ValueError, match=message) as error:
        make(**config)
    assert "\n" not in str(error.value)


def test_env_checkers_pass():
    env = gym.make(ENV_ID, render_mode="rgb_array", config=INTERSECTIONS)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env.unwrapped, skip_render_check=False)
        sb3_check_env(gym.make(ENV_ID).unwrapped, warn=True)


CONFIG = Path(__file__).resolve().parents[3] / "configs" / "active_perception_street.yaml"


def test_the_shipped_street_config_trains_active_icarus_from_the_cli(tmp_path):
    run = tmp_path / "run"
    args = ["train", str(CONFIG), "--out", str(run), "--no-progress", "--set", "budget.timesteps=400"]
    assert main([*args, "--set", "evaluation.interval=200"]) == 0
    agent = ActiveIcarus.load(run / "model.npz")
    assert agent.num_timesteps == 400 and agent.aliasing == "suppress"
    assert agent.perceptual_actions == (7, 8)
    assert np.any(agent.q_table.to_array()[:, 7:] != 0)  # it learned values of looking
    assert main(["evaluate", str(run), "--episodes", "1"]) == 0


class LookAtTheLightThenAccelerate:
    """Requests next_light once per decision, then +5 ft/s^2."""

    def predict(self, obs, deterministic=True):
        return (8 if obs[-1] == 0 else 4), None


def test_the_looking_report_sorts_street_decisions_by_the_light_ahead():
    env = make(road={"segments": LIGHT_AHEAD}, **NO_TRAFFIC)
    seen_ = looking(LookAtTheLightThenAccelerate(), env, [0])
    assert list(seen_["decisions"]) == list(STREET_SITUATIONS)
    # the front bumper at 8.2 + 2.5 t^2 ft is within 150 ft of the line (at 200 ft) from t = 4.09 s and
    # passes it at 8.76 s, on green (until 10 s): the decisions starting at 4.5, 5, ..., 8.5 s
    assert seen_["decisions"]["green light near"] == 9 and seen_["decisions"]["red/yellow light near"] == 0
    assert seen_["decisions"]["close car ahead"] == 0 and seen_["requests_per_decision"] == 1.0
    assert seen_["request_rate"]["green light near"] == {"ahead_own_lane": 0.0, "next_light": 1.0}


def test_the_shipped_street_comparison_gives_the_active_methods_their_own_env():
    config, methods = load_compare_config(
        Path(__file__).resolve().parents[3] / "configs" / "compare_active_perception_street.yaml"
    )
    assert config.seeds == 10 and config.env.id == "pharos-street-v0" and config.budget_timesteps == 30000
    passive = {"id": "pharos-street-v0", "config": INTERSECTIONS, "kwargs": {}}
    assert methods["icarus_passive"]["env"] == methods["rule_based"]["env"] == passive
    for name in ("icarus_active_suppress", "icarus_active_no_suppression"):
        assert methods[name]["env"] == {"id": ENV_ID, "config": INTERSECTIONS, "kwargs": {}}
        assert methods[name]["budget"] == {"timesteps": 30000}
    assert methods["icarus_active_suppress"]["agent"]["aliasing"] == "suppress"
    assert methods["icarus_active_no_suppression"]["agent"]["aliasing"] == "none"
