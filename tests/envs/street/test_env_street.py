"""pharos-street-v0: known answers for bends, lights, violations, percepts, zombies, frames, seeds."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from envs.street.render import LIGHT_RGB
from envs.street.road import StopLine, advisory_speed_ftps

HALF_CAR_FT = 2.5 / 0.3048  # highway-env's 5 m car: front bumper 8.2 ft ahead of the centre


def make(segments, **config):
    env = gym.make(
        "pharos-street-v0",
        config={"road": {"segments": segments}, "traffic": None, "zombies": {"count": 0}, **config},
    )
    env.reset(seed=0)
    return env


def drive(env, *accelerations):
    for a in accelerations:
        result = env.step(env.unwrapped.encode_command(a))
    return result


RED_FROM_THE_START = {"type": "signal", "green_s": 1, "yellow_s": 1, "red_s": 100, "offset_s": 2}


def test_bend_advisory_speed_is_aashto_point_mass_formula():
    # R = V^2 / (15 (e + f)): V = 30 mph, e + f = 0.2 gives R = 300 ft; sqrt(g R (e + f)) = 43.94 ft/s (30 mph = 44)
    assert advisory_speed_ftps(300.0, 0.04, 0.16) == pytest.approx(math.sqrt(32.174 * 300 * 0.2))
    assert advisory_speed_ftps(300.0, 0.04, 0.16) == pytest.approx(44.0, rel=2e-3)
    assert advisory_speed_ftps(100.0, 0.0, 0.16) == pytest.approx(22.689, abs=1e-3)


def test_light_phase_at_a_given_time():
    line = StopLine(0, "signal", 0.0, 40.0, green_s=20, yellow_s=4, red_s=20, offset_s=5)
    assert line.light(0.0) == ("green", pytest.approx(5.0))
    assert line.light(16.0) == ("yellow", pytest.approx(1.0))
    assert line.light(30.0) == ("red", pytest.approx(11.0))
    assert line.light(40.0) == ("green", pytest.approx(1.0))  # 45 s into a 44 s cycle


def test_running_a_red_light_is_a_counted_penalised_violation():
    env = make([{"type": "straight", "length_ft": 100}, RED_FROM_THE_START])
    # +20 ft/s^2: x = 2.5 n^2 ft after n steps; the front (x + 8.2 ft) passes 100 ft in step 7
    *_, info = drive(env, *[20] * 6)
    assert info["violations"] == 0
    _, reward, terminated, _, info = drive(env, 20)
    assert info["violations"] == 1 and info["rewards"]["violation"] == 1.0
    assert info["violation_events"] == [{"kind": "red_light", "segment": 1, "line_ft": 100.0}]
    t = info["rewards"]
    assert t["progress"] == pytest.approx(2.5 * (49 - 36))
    assert reward == pytest.approx(0.01 * t["progress"] - 2 * t["speed_limit"] - 0.02 * 0.5 - 5.0)
    assert not terminated  # no cross traffic
    _, _, _, _, info = drive(env, 0)
    assert info["violations"] == 1 and info["rewards"]["violation"] == 0.0  # counted once per lap


def test_red_light_with_cross_traffic_is_a_collision():
    env = make([{"type": "straight", "length_ft": 100}, {**RED_FROM_THE_START, "cross_traffic": True}])
    *_, info = drive(env, *[20] * 6)
    _, _, terminated, _, info = drive(env, 20)
    assert terminated and info["crashed"] and info["violations"] == 1 and info["rewards"]["collision"] == 1.0


def test_green_and_yellow_are_not_violations():
    for offset in (0.0, 101.0):  # green for 100 s; yellow from 100 s for 10 s
        env = make(
            [
                {"type": "straight", "length_ft": 100},
                {**RED_FROM_THE_START, "green_s": 100, "yellow_s": 10, "offset_s": offset},
            ]
        )
        *_, info = drive(env, *[20] * 8)
        assert info["position_ft"] > 140 and info["violations"] == 0


def test_passing_a_stop_sign_without_stopping_is_a_violation():
    env = make([{"type": "straight", "length_ft": 100}, {"type": "stop_sign"}])
    *_, info = drive(env, *[20] * 7)
    assert info["violation_events"] == [{"kind": "stop_sign", "segment": 1, "line_ft": 100.0}]


STOP_AT_60_FT = (10, 10, *[0] * 9, *[-5] * 4)


def test_stopping_at_the_stop_sign_then_going_is_not():
    env = make([{"type": "straight", "length_ft": 100}, {"type": "stop_sign"}])
    # 2 x +10 (10 ft/s, x = 5 ft), 9 x 0 (x = 50 ft), 4 x -5 (stopped at x = 60 ft: front 31.8 ft before the
    # line, outside the 30 ft zone), then creep: (+5, -5) twice, 1.25 ft each (x = 62.5 ft: front 29.3 ft before it)
    *_, info = drive(env, *STOP_AT_60_FT)
    assert info["speed_ftps"] == 0.0 and info["position_ft"] == pytest.approx(60.0)
    *_, info = drive(env, 5, -5, 5, -5)
    assert info["speed_ftps"] == pytest.approx(0.0, abs=1e-9) and info["position_ft"] == pytest.approx(62.5)
    *_, info = drive(env, *[20] * 4)
    assert info["position_ft"] > 100 and info["violations"] == 0


def test_stop_outside_the_zone_does_not_count():
    env = make([{"type": "straight", "length_ft": 100}, {"type": "stop_sign"}])
    *_, info = drive(env, *STOP_AT_60_FT, *[20] * 4)  # stopped 31.8 ft before the line, then went
    assert info["violations"] == 1


def test_bend_speed_term_is_seconds_above_advisory_plus_margin():
    env = make([{"type": "straight", "length_ft": 50}, {"type": "bend", "radius_ft": 100, "angle_deg": 90}])
    # advisory 22.69 ft/s, + 3 ft/s margin; at 30 ft/s from x = 22.5 ft (t = 1.5 s); the centre enters at 50 ft
    *_, info = drive(env, 20, 20, 20, 0)
    assert info["rewards"]["bend_speed"] == 0.0
    *_, info = drive(env, 0)  # frames end at 40.5 .. 52.5 ft: one 0.1 s frame in the bend
    assert info["rewards"]["bend_speed"] == pytest.approx(0.1)
    _, reward, terminated, _, info = drive(env, 0)
    assert info["rewards"]["bend_speed"] == pytest.approx(0.5) and not terminated
    assert reward == pytest.approx(0.01 * 15.0 - 0.02 * 0.5 - 2.0 * 0.5)


def test_far_above_the_advisory_leaves_the_road():
    env = make([{"type": "straight", "length_ft": 200}, {"type": "bend", "radius_ft": 100, "angle_deg": 90}])
    # skid speed sqrt(32.174 x 100 x 0.5) = 40.1 ft/s; at 45 ft/s (x = 61.25 ft after 2.5 s) on to the bend
    _, _, terminated, _, info = drive(env, 20, 20, 20, 20, 10)
    while not terminated:
        _, _, terminated, _, info = drive(env, 0)
    assert info["left_road"] and info["crashed"] and info["rewards"]["collision"] == 1.0
    assert 200 < info["position_ft"] < 225  # left the road in the step its centre entered the bend


def test_percepts_only_for_the_features_the_road_has():
    plain = make([{"type": "straight", "length_ft": 300}])
    assert plain.unwrapped.percept_names == ("speed", "gap_ahead")
    env = make([{"type": "straight", "length_ft": 100}, RED_FROM_THE_START])
    names = env.unwrapped.percept_names
    assert names == ("speed", "gap_ahead", "distance_to_stop_line", "stop_line_kind", "light_state", "light_time")
    obs, _ = env.reset(seed=0)
    values = dict(zip(names, obs.tolist()))
    assert values["distance_to_stop_line"] == pytest.approx(100 - HALF_CAR_FT, abs=1e-3)
    assert values["stop_line_kind"] == 1.0 and values["light_state"] == 3.0 and values["light_time"] == 0.0
    bend = make(
        [
            {"type": "straight", "length_ft": 100},
            {"type": "bend", "radius_ft": 100, "angle_deg": 30},
            {"type": "speed_sign", "speed_limit_ftps": 30},
        ]
    )
    obs, _ = bend.reset(seed=0)
    values = dict(zip(bend.unwrapped.percept_names, obs.tolist()))
    assert values["distance_to_bend"] == pytest.approx(100 - HALF_CAR_FT, abs=1e-3)
    assert values["bend_advisory_speed"] == pytest.approx(22.689, abs=1e-3) and values["speed_limit"] == 44.0


def test_a_speed_sign_changes_the_limit_the_penalty_uses():
    env = make([{"type": "straight", "length_ft": 20}, {"type": "speed_sign", "speed_limit_ftps": 10}])
    *_, info = drive(env, 20, 0, 0, 0, 0)  # 10 ft/s from 0.5 s (x = 2.5 ft), the centre passes the sign at 2.25 s
    assert info["speed_limit_ftps"] == 10.0 and info["rewards"]["speed_limit"] == 0.0
    *_, info = drive(env, 5)  # 10 -> 12.5 ft/s: above the 10 ft/s limit all 0.5 s
    assert info["rewards"]["speed_limit"] == pytest.approx(0.5)


def test_zombies_queue_at_a_red_light():
    env = make(
        [{"type": "straight", "length_ft": 400}, RED_FROM_THE_START],
        zombies={"count": 2, "first_position_ft": 150, "spacing_ft": 60, "desired_speeds_ftps": [40.0]},
    )
    drive(env, *[0] * 60)
    zombies = [v for v in env.unwrapped.road.vehicles if v is not env.unwrapped.vehicle]
    fronts_ft = sorted(float(z.position[0]) / 0.3048 + HALF_CAR_FT for z in zombies)
    assert all(abs(float(z.speed)) < 0.1 for z in zombies)
    assert 370 < fronts_ft[1] < 400 and fronts_ft[0] < fronts_ft[1] - 16.4  # the first at the line, one behind


def test_zombies_stop_at_a_stop_sign_then_go():
    env = make(
        [{"type": "straight", "length_ft": 300}, {"type": "stop_sign"}],
        zombies={"count": 1, "first_position_ft": 150, "desired_speeds_ftps": [40.0]},
    )
    zombie = env.unwrapped.road.vehicles[1]
    slowest = math.inf
    for _ in range(30):
        drive(env, 0)
        if float(zombie.position[0]) / 0.3048 < 300:
            slowest = min(slowest, float(zombie.speed) / 0.3048)
    assert slowest < 1.0 and float(zombie.position[0]) / 0.3048 > 340


def test_zombies_slow_for_a_bend():
    env = make(
        [{"type": "straight", "length_ft": 600}, {"type": "bend", "radius_ft": 100, "angle_deg": 90}],
        zombies={"count": 1, "first_position_ft": 100, "desired_speeds_ftps": [44.0]},
    )
    zombie = env.unwrapped.road.vehicles[1]
    fastest_in_bend = 0.0
    for _ in range(40):
        drive(env, 0)
        x = float(zombie.position[0]) / 0.3048
        if 600 <= x <= 600 + 100 * math.pi / 2:
            fastest_in_bend = max(fastest_in_bend, float(zombie.speed) / 0.3048)
    assert 15 < fastest_in_bend <= 22.69 + 3.0  # within the bend-speed margin of the 22.69 ft/s advisory


def test_same_seed_same_street_and_laps():
    def lap(seed):
        env = gym.make("pharos-street-v0")
        obs, info = env.reset(seed=seed)
        observations = [obs]
        for a in [6, 5, 3, 0, 4] * 8:
            obs, *_ = env.step(a)
            observations.append(obs)
        return info["street"], info["traffic"], np.array(observations)

    a, b, c = lap(3), lap(3), lap(4)
    assert a[0] == b[0] and a[1] == b[1] and np.array_equal(a[2], b[2])
    assert a[0] != c[0]


@pytest.mark.parametrize("preset", ["intersections", "closely_spaced", "bends", "mixed"])
def test_generated_streets_fit_the_road(preset):
    env = gym.make("pharos-street-v0", config={"road": {"preset": preset}})
    for seed in range(3):
        _, info = env.reset(seed=seed)
        kinds = {s["type"] for s in info["street"]}
        assert kinds <= {"straight", "bend", "signal", "stop_sign", "speed_sign"}
        street = env.unwrapped.street
        assert sum(s.length_along_ft for s in street.segments) <= 3500 - 200
    if preset == "closely_spaced":
        lines = [line.line_ft for line in street.stop_lines]
        gaps = np.diff(lines)
        assert (gaps < 200).all()  # AASHTO's stopping sight distance at 30 mph (44 ft/s): 200 ft


def test_frames_show_the_light_colour():
    env = gym.make(
        "pharos-street-v0",
        render_mode="rgb_array",
        config={
            "road": {"segments": [{"type": "straight", "length_ft": 60}, RED_FROM_THE_START]},
            "traffic": None,
            "zombies": {"count": 0},
        },
    )
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (150, 600, 3)
    red = np.all(frame == np.array(LIGHT_RGB["red"], dtype=np.uint8), axis=-1)
    green = np.all(frame == np.array(LIGHT_RGB["green"], dtype=np.uint8), axis=-1)
    white = np.all(frame == 255, axis=-1)
    assert red.sum() > 10 and green.sum() == 0 and white.sum() > 10  # the light, the stop line
    assert np.array_equal(env.unwrapped.vehicle.position, [0.0, 0.0])  # drawing moved nothing


@pytest.mark.parametrize("preset", ["intersections", "mixed"])
def test_both_env_checkers_pass(preset):
    import warnings

    from gymnasium.utils.env_checker import check_env as gym_check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*pharos-street-v0 is out of date", category=DeprecationWarning)
        gym_check_env(
            gym.make("pharos-street-v0", render_mode="rgb_array", config={"road": {"preset": preset}}).unwrapped,
            skip_render_check=False,
        )
        sb3_check_env(gym.make("pharos-street-v0", config={"road": {"preset": preset}}).unwrapped, warn=True)
