"""pharos-street-v1: cross vehicles, all-red, two-way stops, holding, the committed-violation term,
the v1 percepts and bins, presets, bad input; known answers computed by hand."""

from __future__ import annotations

import math

import gymnasium as gym
import pytest

import envs  # noqa: F401
from envs.street.config_v1 import STREET_V1_PRESETS, StreetV1Config, ite_all_red_s, saturation_flow_vph
from envs.street.cross_traffic import CROSS_REACH_M, CrossVehicle, cross_light
from envs.street.road import StopLine
from icarus.interface import default_discretizer_of
from icarus_common.errors import ConfigError

HALF_CAR_FT = 2.5 / 0.3048
RED_FROM_THE_START = {"type": "signal", "green_s": 1, "yellow_s": 1, "red_s": 100, "offset_s": 2}


def make(segments, env_id="pharos-street-v1", **config):
    env = gym.make(env_id, config={"road": {"segments": segments}, "traffic": None, **config})
    env.reset(seed=0)
    return env


def drive(env, *accelerations):
    for a in accelerations:
        result = env.step(env.unwrapped.encode_command(a))
    return result


def test_all_red_is_the_ite_red_clearance():
    # r = (W + L) / v: (40 ft + 20 ft) / 44 ft/s = 1.364 s
    assert ite_all_red_s(40.0, 44.0) == pytest.approx(60.0 / 44.0)
    env = make([{"type": "straight", "length_ft": 100}, RED_FROM_THE_START])
    assert env.unwrapped.all_red_s == {1: pytest.approx(60.0 / 44.0)}
    env = make([{"type": "straight", "length_ft": 100}, RED_FROM_THE_START], cross_traffic={"all_red_s": 2.5})
    assert env.unwrapped.all_red_s == {1: 2.5}


def test_cross_light_is_all_red_green_yellow_all_red_inside_our_red():
    line = StopLine(0, "signal", 0.0, 40.0, green_s=10, yellow_s=4, red_s=20, offset_s=0)
    # our red from 14 s for 20 s; all-red 1.5 s: cross green 15.5 .. 28.5 s, yellow .. 32.5 s, red .. 34 s
    expected = {0.0: "red", 13.9: "red", 15.4: "red", 15.6: "green", 28.4: "green", 28.6: "yellow", 32.4: "yellow"}
    expected |= {32.6: "red", 34.5: "red", -10.0: "green", -5.0: "yellow", -1.0: "red"}  # cycle 34 s: -10 s = 24 s
    for t, state in expected.items():
        assert cross_light(line, 1.5, t) == state, t


def test_saturation_flow_is_idms():
    # 30 ft/s = 9.144 m/s: 3600 x 9.144 / (10 + 9.144 x 1.5) = 1388 vehicles/h
    assert saturation_flow_vph(30.0) == pytest.approx(3600 * 9.144 / (10 + 9.144 * 1.5))


def test_braking_at_a_standstill_holds_unfiltered_on_v1_only():
    segments = [{"type": "straight", "length_ft": 300}]
    v1 = make(segments)
    _, reward, _, _, info = drive(v1, -20)
    assert info["filtered"] == [] and info["immediate_penalty"] == 0.0 and info["speed_ftps"] == 0.0
    assert reward == pytest.approx(-0.02 * 0.5)  # only the time term
    assert v1.unwrapped.get_available_actions() == list(range(7))
    v0 = make(segments, "pharos-street-v0", zombies={"count": 0})
    _, reward, _, _, info = drive(v0, -20)
    assert info["filtered"] == ["brake_at_standstill"] and reward == pytest.approx(-1.0 - 0.02 * 0.5)


def test_a_red_run_is_charged_on_the_decision_it_became_unavoidable():
    env = make([{"type": "straight", "length_ft": 100}, RED_FROM_THE_START])
    # +20 ft/s^2: after n steps x = 2.5 n^2 ft, v = 10 n ft/s; line distance 100 - x - 8.2 ft.
    # n = 3: 69.3 ft >= 30^2 / 40 + 30 x 0.5 = 37.5 ft; n = 4: 51.8 ft < 40^2 / 40 + 40 x 0.5 = 60 ft
    *_, info = drive(env, 20, 20, 20)
    assert info["violations_committed"] == 0
    _, reward, _, _, info = drive(env, 20)
    assert info["rewards"]["violation_committed"] == 1.0 and info["violations"] == 0
    t = info["rewards"]
    assert reward == pytest.approx(0.01 * t["progress"] - 2 * t["speed_limit"] - 0.02 * 0.5 - 5.0)
    *_, info = drive(env, 20, 20)
    assert info["violations"] == 0
    _, reward, terminated, _, info = drive(env, 20)  # the front crosses in step 7 (as on v0)
    assert info["violations"] == 1 and info["rewards"]["violation"] == 1.0
    assert info["rewards"]["violation_committed"] == 0.0 and info["violations_committed"] == 1
    assert not terminated  # no cross car: a violation, not a crash
    t = info["rewards"]
    assert reward == pytest.approx(0.01 * t["progress"] - 2 * t["speed_limit"] - 0.02 * 0.5)  # weight 0 on v1


def test_a_yellow_reached_before_red_is_not_charged():
    yellow = {**RED_FROM_THE_START, "green_s": 100, "yellow_s": 10, "offset_s": 101.0}  # yellow for 9 s
    env = make([{"type": "straight", "length_ft": 100}, yellow])
    *_, info = drive(env, *[20] * 8)
    assert info["position_ft"] > 140 and info["violations"] == 0 and info["violations_committed"] == 0


def test_a_stop_sign_run_is_charged_at_the_crossing():
    env = make([{"type": "straight", "length_ft": 100}, {"type": "stop_sign"}], cross_traffic={"flow_vph": 0})
    *_, info = drive(env, *[20] * 6)
    assert info["violations_committed"] == 0
    *_, info = drive(env, 20)
    assert info["violation_events"] == [{"kind": "stop_sign", "segment": 1, "line_ft": 100.0}]
    assert info["rewards"]["violation_committed"] == 1.0


def _standing_cross_car(env) -> CrossVehicle:
    """A cross car standing across the robot's lane in the junction of segment 1 (the near cross lane)."""
    road = env.unwrapped.road
    lanes = road.cross.active[1]
    for lane in lanes:
        lane.vehicles.clear()
        lane.rate_per_s = 0.0
        lane.pending = 0
        lane.next_arrival_s = math.inf
    lane = lanes[0]  # x = the junction's middle - 2 m: the car spans middle - 3 m .. middle - 1 m
    car = CrossVehicle(road, lane, 0.0, 10.0)
    car.s = CROSS_REACH_M
    car.position[1] = 0.0
    car.target_speed = 1e-3  # IDM's not_zero floor: it stays put
    lane.vehicles.append(car)
    return car


def test_driving_into_a_cross_car_is_highway_envs_collision():
    env = make([{"type": "straight", "length_ft": 100}, {"type": "stop_sign"}], cross_traffic={"flow_vph": 100})
    car = _standing_cross_car(env)
    # the car's near side: middle (120 ft) - 3 m = 110.2 ft; the robot's front (x + 8.2 ft) reaches it in
    # step 7 (x = 90 ft after 6 steps, 122.5 ft after 7)
    *_, terminated, _, info = drive(env, *[20] * 6)
    assert not terminated
    _, _, terminated, _, info = drive(env, 20)
    assert terminated and info["crashed"] and info["rewards"]["collision"] == 1.0 and car.crashed
    assert 110.2 - HALF_CAR_FT < info["position_ft"] < 122.5  # hit within the frames that reach the car


def test_cross_vehicles_queue_on_their_red_and_cross_on_their_green():
    signal = {"type": "signal", "green_s": 20, "yellow_s": 4, "red_s": 20, "offset_s": 0, "cross_traffic": True}
    env = make([{"type": "straight", "length_ft": 300}, signal], cross_traffic={"flow_vph": 250})
    road = env.unwrapped.road
    crossing, stopped = [], []
    for _ in range(88):  # 44 s: our green, yellow, red (the cross green from 25.4 s to 38.6 s), our green
        drive(env, 0)  # the robot stays at 0 ft
        for lane in road.cross.active[1]:
            for v in lane.vehicles:
                in_street = abs(float(v.position[1])) < 3.0
                if in_street:
                    crossing.append(road.time_s)
                if road.time_s < 24 and lane.stop_s - 20 < v.s + 2.5 <= lane.stop_s:
                    stopped.append(v.speed)
    assert crossing and all(25.4 < t < 38.6 + 2.0 for t in crossing)  # only on the cross green (+ clearing)
    assert stopped and min(stopped) < 0.1  # a queue at the cross stop line during our green


def test_same_seed_same_cross_traffic():
    def positions(seed):
        env = gym.make("pharos-street-v1", config={"road": {"preset": "intersections"}})
        env.reset(seed=seed)
        seen = []
        for _ in range(80):
            seen += [tuple(v.position) for v in env.unwrapped.road.cross.vehicles()]
            if env.step(4)[2]:
                break
        return seen

    assert positions(3) == positions(3) and positions(3) and positions(3) != positions(4)


def test_v1_percepts_known_values():
    segments = [
        {"type": "straight", "length_ft": 100},
        {"type": "signal", "green_s": 1, "yellow_s": 4, "red_s": 100, "offset_s": 0},
        {"type": "straight", "length_ft": 200},
        {"type": "speed_sign", "speed_limit_ftps": 30},
        {"type": "straight", "length_ft": 200},
        {"type": "stop_sign"},
    ]
    env = make(segments)
    names = env.unwrapped.percept_names
    assert names == (
        "speed", "gap_ahead", "closing_speed", "distance_to_stop_line", "stop_line_kind", "light_state",
        "light_time", "speed_limit", "stopping_margin_ft", "light_time_left_s", "distance_to_speed_sign",
        "next_speed_limit", "cross_gap_enough",
    )  # fmt: skip
    obs, *_ = drive(env, 20)  # 0.5 s: x = 2.5 ft, v = 10 ft/s, yellow since 0 s (1 s green from offset 0)
    values = dict(zip(names, obs.tolist()))
    front = 2.5 + HALF_CAR_FT
    assert values["stopping_margin_ft"] == pytest.approx(100 - front - 100 / 40, abs=1e-4)
    assert values["light_time_left_s"] == pytest.approx(0.0)  # green until 1 s
    obs, *_ = drive(env, 0, 0)  # 1.5 s: x = 12.5 ft, yellow since 0.5 s
    values = dict(zip(names, obs.tolist()))
    assert values["light_time_left_s"] == pytest.approx(3.5, abs=1e-5)
    assert values["distance_to_speed_sign"] == pytest.approx(340 - 12.5 - HALF_CAR_FT, abs=1e-4)
    assert values["next_speed_limit"] == 30.0 and values["speed_limit"] == 44.0
    assert values["cross_gap_enough"] == 0.0  # the next line is the signal's


def test_cross_gap_percept_at_a_stop_sign():
    env = make([{"type": "straight", "length_ft": 100}, {"type": "stop_sign"}], cross_traffic={"flow_vph": 100})
    names = env.unwrapped.percept_names
    _standing_cross_car(env)
    obs, *_ = drive(env, 0)
    assert dict(zip(names, obs.tolist()))["cross_gap_enough"] == 1.0  # a car stands in the junction
    for lane in env.unwrapped.road.cross.active[1]:
        lane.vehicles.clear()
    obs, *_ = drive(env, 0)
    assert dict(zip(names, obs.tolist()))["cross_gap_enough"] == 2.0


def test_v1_default_bins_are_fine_near_the_gap_and_the_margin():
    env = gym.make("pharos-street-v1", config={"road": {"preset": "mixed"}})
    env.reset(seed=0)
    bins = default_discretizer_of(env)
    assert bins["gap_ahead"] == [0, 5, 10, 15, 20, 25, 35, 50, 100, 200, 499.9, 501]
    assert bins["closing_speed"] == [-100, -10, -2.5, 2.5, 5, 10, 20, 100]
    assert bins["stopping_margin_ft"] == [-400, -20, -10, -5, 0, 5, 10, 20, 40, 80, 150, 499.9, 501]
    assert set(bins) == set(env.unwrapped.percept_names)
    coarse = gym.make("pharos-street-v1", config={"road": {"preset": "mixed"}, "fine_gap_bins": False})
    coarse.reset(seed=0)
    assert default_discretizer_of(coarse)["gap_ahead"] == [0, 25, 50, 100, 200, 499.9, 501]


@pytest.mark.parametrize("preset", list(STREET_V1_PRESETS))
def test_presets_build_and_their_percepts_follow_the_features(preset):
    env = gym.make("pharos-street-v1", config={"road": {"preset": preset}})
    _, info = env.reset(seed=0)
    kinds = [s["type"] for s in info["street"]]
    if preset == "intersection_no_traffic":
        assert kinds == ["straight", "signal", "straight", "stop_sign"]
        assert not env.unwrapped.road.cross.junctions and len(env.unwrapped.road.vehicles) == 1  # the robot alone
    assert "closing_speed" in env.unwrapped.percept_names


def test_intersections_has_cross_vehicles_and_queues():
    env = gym.make("pharos-street-v1", config={"road": {"preset": "intersections"}})
    env.reset(seed=0)
    most = 0
    for _ in range(60):
        *_, terminated, _, info = env.step(4)
        if terminated:
            break
        most = max(most, info["cross_vehicles"])
    assert most >= 2 and len(env.unwrapped.road.vehicles) > 1


STRAIGHT = {"type": "straight", "length_ft": 100}


@pytest.mark.parametrize(
    ("config", "message"),
    [
        (
            {"road": {"segments": [STRAIGHT, {"type": "signal", "red_s": 6, "cross_traffic": True}]}},
            "cross_traffic.all_red_s: 2 x 1.36 s all-red + 4 s cross yellow leave no cross green in red_s 6 s "
            "of road.segments.1 (signal)",
        ),
        (
            {"road": {"preset": "intersections"}, "cross_traffic": {"all_red_s": 6}},
            "cross_traffic.all_red_s: 2 x 6 s all-red + 4 s cross yellow leave no cross green in "
            "road.generate.red_s's low 15 s",
        ),
        (
            {
                "road": {"segments": [STRAIGHT, {"type": "signal", "cross_traffic": True}]},
                "cross_traffic": {"flow_vph": 600},
            },
            "cross_traffic.flow_vph: 600 vehicles/h per cross lane is more than the junction of road.segments.1 "
            "(signal) can pass, 419 (saturation flow x cross green 13.3 s / cycle 44 s)",
        ),
        (
            {"road": {"segments": [STRAIGHT, {"type": "stop_sign"}]}, "cross_traffic": {"flow_vph": 1500}},
            "cross_traffic.flow_vph: 1500 vehicles/h per cross lane of road.segments.1 (stop_sign) is more than a "
            "cross lane can carry, 1388 (IDM's saturation flow)",
        ),
        (
            {"road": {"segments": [STRAIGHT, {"type": "stop_sign"}, {"type": "signal"}]}},
            "road.segments.2 (signal) shares the junction of segment 1 (stop_sign); a junction has one control",
        ),
        (
            {"road": {"segments": [STRAIGHT]}, "percepts": ["speed", "gap_ahead", "cross_gap_enough"]},
            "percepts: 'cross_gap_enough' needs a stop_sign on the road, and this road has none",
        ),
        (
            {"road": {"preset": "mixed"}, "cross_traffic": {"flow_vph": 400}},
            "cross_traffic.flow_vph: 400 vehicles/h per cross lane is more than the junction can pass, "
            "249 (saturation flow x cross green 7 s / cycle 39 s)",
        ),
    ],
)
def test_impossible_cross_traffic_is_a_one_line_error(config, message):
    with pytest.raises(ValueError) as error:
        gym.make("pharos-street-v1", config=config)
    assert str(error.value) == message


def test_v1_default_config_validates_every_preset():
    for preset in STREET_V1_PRESETS:
        StreetV1Config(road={"preset": preset})


@pytest.mark.parametrize("env_id", ["pharos-street-v0", "pharos-street-v1"])
def test_segments_are_parsed_once_per_config_not_per_reset(env_id, monkeypatch):
    import envs.street.config as config
    import envs.street.generate as generate

    calls = {"parse": 0, "generate": 0}
    parse, validate = config.parse_segment, config.GenerateConfig.__init__

    def counted_parse(*args, **kwargs):
        calls["parse"] += 1
        return parse(*args, **kwargs)

    def counted_validate(self, *args, **kwargs):
        calls["generate"] += 1
        validate(self, *args, **kwargs)

    fixed = gym.make(env_id, config={"road": {"segments": [STRAIGHT, {"type": "signal"}]}})
    generated = gym.make(env_id)
    fixed.reset(seed=0)
    generated.reset(seed=0)
    monkeypatch.setattr(generate, "parse_segment", counted_parse)
    monkeypatch.setattr(config.GenerateConfig, "__init__", counted_validate)
    fixed.reset(seed=1)
    assert calls == {"parse": 0, "generate": 0}  # the models of the config, as they are
    _, info = generated.reset(seed=1)
    blocks = sum(1 for s in info["street"] if s["type"] != "straight")
    assert calls["generate"] == 0  # the preset's spec, validated with the config
    assert calls["parse"] in (blocks, blocks + 1)  # each drawn block once (+ one that did not fit); straights typed


STOPPED_AT_SIGN_PERCEPTS = ["speed", "gap_ahead", "distance_to_stop_line", "cross_gap_enough", "stopped_at_sign"]


def _stop_sign_street():
    env = make(
        [{"type": "straight", "length_ft": 100}, {"type": "stop_sign"}],
        cross_traffic={"flow_vph": 100},
        percepts=STOPPED_AT_SIGN_PERCEPTS,
    )
    return env, STOPPED_AT_SIGN_PERCEPTS


def _stopped_at_sign(result) -> tuple[float, float]:
    values = dict(zip(STOPPED_AT_SIGN_PERCEPTS, result[0].tolist()))
    return values["stopped_at_sign"], values["distance_to_stop_line"]


def test_stopped_at_sign_follows_the_stop_and_the_junction():
    env, _ = _stop_sign_street()
    _standing_cross_car(env)
    for lane in env.unwrapped.road.cross.active[1]:
        lane.vehicles.clear()  # no cross car at all: the gap is always enough
    # +20 twice (20 ft/s at x = 10 ft), then 2.5 s at 20 ft/s: the front is 100 - 60 - 8.2 = 31.8 ft from
    # the line, outside the 30-ft stop zone, and moving: not stopped yet.
    drive(env, 20, 20, 0, 0, 0, 0)
    assert _stopped_at_sign(drive(env, 0)) == (1.0, pytest.approx(31.8, abs=0.05))
    assert _stopped_at_sign(drive(env, -20)) == (1.0, pytest.approx(24.3, abs=0.05))  # 10 ft/s in the zone
    assert _stopped_at_sign(drive(env, -20)) == (2.0, pytest.approx(21.8, abs=0.05))  # stopped in the zone
    assert _stopped_at_sign(drive(env, 20, 20)) == (2.0, pytest.approx(11.8, abs=0.05))  # still before the line
    # The front crosses the line (x = 92.5 + 8.2 > 100): inside the junction (to 140 ft), the gap enough.
    assert _stopped_at_sign(drive(env, 20))[0] == 3.0
    drive(env, 20)  # x = 110 ft: the rear at 110 + 8.2 - 16.4 = 101.8 ft, inside
    assert _stopped_at_sign(drive(env, 20))[0] == 3.0  # rear at 124.3 ft
    assert _stopped_at_sign(drive(env, 20))[0] == 0.0  # rear at 151.8 ft, past 140: out, no stop sign ahead


def test_stopped_at_sign_is_4_inside_the_junction_without_the_cross_gap():
    env, _ = _stop_sign_street()
    drive(env, 20, 20, 0, 0, 0, 0, 0, -20, -20)
    _standing_cross_car(env)
    assert _stopped_at_sign(drive(env, 20, 20)) == (2.0, pytest.approx(11.8, abs=0.05))
    assert _stopped_at_sign(drive(env, 20))[0] == 4.0  # a car stands in the junction the robot entered


def test_stopped_at_sign_is_opt_in():
    for preset in STREET_V1_PRESETS:
        assert "stopped_at_sign" not in StreetV1Config(road={"preset": preset}).percept_names()
    with pytest.raises(ConfigError, match="'stopped_at_sign' needs a stop_sign on the road, and this road has none"):
        make([STRAIGHT], percepts=["speed", "gap_ahead", "stopped_at_sign"])
