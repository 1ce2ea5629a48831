"""Seeded random traffic (pharos-*-v1, the traffic: section): varies by seed, repeats per seed, fits, is refused clearly."""

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from envs.env_config import CAR_LENGTH_FT, MultilaneV1Config, TrafficConfig
from envs.segment_road import SegmentRoad
from envs.traffic import draw_traffic, lane_capacity, most_zombies

FT = 0.3048


def traffic_of(env, seed):
    _, info = env.reset(seed=seed)
    return info["traffic"]


def test_multilane_v1_traffic_differs_by_seed_and_repeats_per_seed():
    env = gym.make("pharos-multilane-v1")
    a, b, a_again = traffic_of(env, 1), traffic_of(env, 2), traffic_of(env, 1)
    assert a == a_again
    assert a != b
    counts = [traffic_of(env, s)["count"] for s in range(40)]
    assert len(set(counts)) > 3  # a Poisson count, not a constant
    assert 8 < np.mean(counts) < 16  # light: 6 / mile / lane x 3 lanes x 0.64 mile = 11.5 expected
    zombies = env.unwrapped.road.vehicles[1:]
    assert [round(z.position[0] / FT, 6) for z in zombies] == [
        round(x, 6) for x in env.unwrapped.lap_traffic.positions_ft
    ]


def test_the_drawn_zombies_are_the_simulated_ones():
    env = gym.make("pharos-multilane-v1", config={"traffic": {"politeness": [0.1, 0.4], "time_headway_s": [1.0, 2.0]}})
    t = traffic_of(env, 7)
    zombies = env.unwrapped.road.vehicles[1:]
    assert len(zombies) == t["count"]
    assert [z.lane_index[2] for z in zombies] == t["lanes"]
    assert [z.target_speed / FT for z in zombies] == pytest.approx(t["desired_speeds_ftps"])
    assert [z.POLITENESS for z in zombies] == t["politeness"]
    assert [z.TIME_WANTED for z in zombies] == t["time_headway_s"]
    assert all(0.1 <= p <= 0.4 for p in t["politeness"]) and all(1.0 <= h <= 2.0 for h in t["time_headway_s"])
    assert all(35.0 <= v <= 60.0 for v in t["desired_speeds_ftps"])


def test_placement_keeps_the_minimum_gap_in_every_lane_even_when_full():
    settings = MultilaneV1Config(traffic=TrafficConfig(count=90))  # exactly the capacity: 3 lanes x 30
    t = settings.traffic
    assert lane_capacity(t, 3500.0) == 30 and most_zombies(t, 3500.0, 3) == 90
    for seed in range(5):
        lap = draw_traffic(t, 3500.0, 3, np.random.default_rng(seed))
        assert lap.count == 90
        for lane in range(3):
            xs = sorted(x for x, lane_id in zip(lap.positions_ft, lap.lanes) if lane_id == lane)
            assert len(xs) == 30
            assert min(np.diff(xs)) >= 100.0 + CAR_LENGTH_FT - 1e-9
            assert 100.0 <= xs[0] and xs[-1] <= 3500.0 - CAR_LENGTH_FT + 1e-9


def test_accel_v1_has_a_random_slower_leader_in_about_half_the_laps():
    env = gym.make("pharos-accel-v1")
    laps = [traffic_of(env, s) for s in range(200)]
    with_leader = [t for t in laps if t["count"]]
    assert all(t["count"] in (0, 1) for t in laps)
    assert 70 <= len(with_leader) <= 130  # Binomial(200, 0.5): outside this with probability < 1e-4
    assert all(200.0 <= t["positions_ft"][0] <= 1500.0 for t in with_leader)
    assert all(30.0 <= t["desired_speeds_ftps"][0] <= 60.0 for t in with_leader)
    obs, _ = env.reset(seed=next(s for s in range(200) if laps[s]["count"]))
    leader_ft = env.unwrapped.lap_traffic.positions_ft[0]
    assert obs[1] == pytest.approx(min(500.0, leader_ft - CAR_LENGTH_FT), abs=1e-3)  # gap_ahead reads the leader


def rollout(env_id, seed, actions):
    env = gym.make(env_id)
    obs, info = env.reset(seed=seed)
    trajectory = [(obs.tolist(), info)]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(int(a))
        trajectory.append((obs.tolist(), reward, terminated, truncated, info))
        if terminated or truncated:
            obs, info = env.reset()
            trajectory.append((obs.tolist(), info))
    return trajectory


@pytest.mark.parametrize(("env_id", "n"), [("pharos-accel-v1", 7), ("pharos-multilane-v1", 21)])
def test_v1_same_seed_same_actions_same_trajectory(env_id, n):
    actions = np.random.default_rng(3).integers(0, n, size=300)
    a = rollout(env_id, 42, actions)
    assert a == rollout(env_id, 42, actions)
    assert a != rollout(env_id, 43, actions)


def test_v0_draws_no_traffic_and_reports_none():
    for env_id in ("pharos-accel-v0", "pharos-multilane-v0"):
        env = gym.make(env_id)
        _, info = env.reset(seed=0)
        assert "traffic" not in info and env.unwrapped.lap_traffic is None
        _, _, _, _, info = env.step(3)
        assert set(info["rewards"]) == {"progress", "speed_limit", "collision"}


@pytest.mark.parametrize(
    ("config", "message"),
    [
        (
            {"traffic": {"count": 1000}},
            "traffic.count (1000) is more than the 90 zombies that fit: 3 lane(s) x 30",
        ),
        ({"traffic": {"density_vpmpl": 300}}, "traffic.density_vpmpl (300 vehicles/mile/lane) is above"),
        ({"traffic": {"desired_speed_ftps": [-5, 40]}}, "traffic.desired_speed_ftps.0 must be in (0, 131.234], got -5"),
        ({"traffic": {"desired_speed_ftps": [50, 40]}}, "traffic.desired_speed_ftps must be [low, high]"),
        ({"traffic": {"preset": "rush"}}, "traffic.preset must be one of 'light', 'medium', 'heavy'"),
        ({"traffic": {"preset": None}}, "traffic needs one of 'traffic.count'"),
        ({"traffic": {"last_position_ft": 50}}, "traffic.last_position_ft (50) must be at least"),
        ({"traffic": {"last_position_ft": 3499}}, "traffic.last_position_ft (3499) must be at most"),
        ({"zombies": {"count": 2}}, "zombies.count (2) must be 0 when 'traffic' is set"),
        ({"traffic": {"min_gap_ft": 0}}, "traffic.min_gap_ft must be in [1, 10000], got 0"),
        ({"traffic": {"spacing": 3}}, "traffic.spacing is an unknown key; allowed keys: preset, count, "),
    ],
)
def test_impossible_traffic_is_one_clear_line(config, message):
    with pytest.raises(ValueError) as error:
        gym.make("pharos-multilane-v1", config=config)
    text = str(error.value)
    assert text.startswith(message), text
    assert "\n" not in text


def test_traffic_null_gives_the_fixed_zombies_on_v1():
    env = gym.make("pharos-multilane-v1", config={"traffic": None, "zombies": {"count": 3}})
    _, info = env.reset(seed=0)
    assert "traffic" not in info and len(env.unwrapped.road.vehicles) == 4


def reference_neighbours(road, vehicle, lane_index):
    """SegmentRoad.neighbour_vehicles before the sorted lane tables: the linear search."""
    centre = road.lane_centres[lane_index[2]]
    s = vehicle.position[0]
    s_front = s_rear = v_front = v_rear = None
    for v in road.vehicles:
        if v is vehicle or abs(v.position[1] - centre) > road._on_lane_half_width:
            continue
        s_v = v.position[0]
        if s <= s_v:
            if s_front is None or s_v <= s_front:
                s_front, v_front = s_v, v
        elif s_rear is None or s_v > s_rear:
            s_rear, v_rear = s_v, v
    return v_front, v_rear


def test_sorted_neighbour_search_finds_what_the_linear_search_found():
    env = gym.make("pharos-multilane-v1", config={"traffic": {"preset": "heavy", "lane_changes": True}})
    rng = np.random.default_rng(0)
    checked = 0
    for seed in range(3):
        env.reset(seed=seed)
        road = env.unwrapped.road
        assert isinstance(road, SegmentRoad)
        road.vehicles[3].position[:] = road.vehicles[4].position  # a tie: equal x in one lane
        road._tables_for = -1
        for _ in range(40):
            for v in road.vehicles:
                for lane in range(3):
                    assert road.neighbour_vehicles(v, ("0", "1", lane)) == reference_neighbours(
                        road, v, ("0", "1", lane)
                    )
                    checked += 1
            _, _, terminated, truncated, _ = env.step(int(rng.integers(21)))
            if terminated or truncated:
                break
    assert checked > 1000


def test_a_density_at_jam_density_is_clipped_to_what_fits_and_never_loops():
    jam = 5280.0 / (100.0 + CAR_LENGTH_FT)
    env = gym.make("pharos-multilane-v1", config={"traffic": {"density_vpmpl": jam}})
    counts = [traffic_of(env, s)["count"] for s in range(10)]
    assert max(counts) <= 90 and min(counts) >= 70  # Poisson mean 3 x 29.1 = 87, clipped at 90
    with pytest.raises(
        ValueError, match=r"traffic.density_vpmpl \(45.5 vehicles/mile/lane\) is above the jam density 45.4"
    ):
        gym.make("pharos-multilane-v1", config={"traffic": {"density_vpmpl": 45.5}})
