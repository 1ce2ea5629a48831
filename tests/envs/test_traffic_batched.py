"""SegmentRoad's batched frame (issue 12 speed-up) against the per-vehicle code it replaces.

The batched act/step are switched off per vehicle by an instance ``batched_act`` / ``batched_step``
of False; a deep copy of the same road then runs every vehicle's own ``act()`` / ``step()``, and
both must agree to the bit on every vehicle's state, frame after frame, including the cases the
batch hands back to the vehicles (equal x on a lane, a robot between lanes, lane-changing zombies,
crashes) and the closest-lane shortcut of ``SegmentNetwork``.
"""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest
from highway_env.road.road import RoadNetwork

import envs  # noqa: F401
from envs import segment_road
from envs.segment_road import SegmentRoad
from envs.zombie_vehicle import ZombieVehicle


def _state(road) -> list[tuple]:
    return [
        (
            v.position.tobytes(),
            float(v.speed).hex(),
            float(v.heading).hex(),
            v.lane_index,
            v.crashed,
            float(getattr(v, "timer", 0.0)).hex(),
            float(v.action["acceleration"]).hex(),
            float(v.action["steering"]).hex(),
        )
        for v in road.vehicles
    ]


def _unbatched(road):
    twin = copy.deepcopy(road)
    for v in twin.vehicles:
        v.batched_act = False
        v.batched_step = False
    return twin


def _run_both(road, robot_command, frames: int = 150, dt: float = 0.1) -> int:
    """Frames on ``road`` (batched) and on an unbatched twin; every frame's states must be identical.
    Returns how many zombie frames the batch did (so the test knows the fast path was taken)."""
    twin = _unbatched(road)
    batched_frames = 0
    for frame in range(frames):
        for r in (road, twin):
            robot_command(r.robot, frame)
        road.act()
        twin.act()
        assert _state(road) == _state(twin), f"act, frame {frame}"
        batched_frames += sum(
            1 for v in road.vehicles if isinstance(v, ZombieVehicle) and not v.crashed and not v.enable_lane_change
        )
        road.step(dt)
        twin.step(dt)
        assert _state(road) == _state(twin), f"step, frame {frame}"
    return batched_frames


def _road(preset: str, seed: int, **traffic) -> SegmentRoad:
    env = gym.make("pharos-multilane-v1", config={"traffic": {"preset": preset, **traffic}})
    env.reset(seed=seed)
    return env.unwrapped.road


def _cruise(robot, frame):
    robot.command(2.0 if frame % 40 < 20 else -1.0, 0)


def _weave(robot, frame):  # lane changes left and right: the robot spends frames between two lanes
    step = {10: -1, 60: 1, 100: 1}.get(frame, 0)
    lane = robot.target_lane_index[2] + step
    robot.command(1.5, step if 0 <= lane < len(robot.road.lanes) else 0)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_batched_frames_equal_the_vehicles_own_act_and_step(seed):
    road = _road("heavy", seed)
    assert _run_both(road, _weave) > 1000


def test_batched_frames_with_lane_changing_zombies_and_crashes():
    road = _road("heavy", 4, lane_changes=True, politeness=[0.0, 0.5])
    for v in road.vehicles[1::3]:  # a third keep their lanes: mixed batched and per-vehicle zombies
        v.enable_lane_change = False
    road.robot.speed = 30.0  # fast into the traffic ahead: crashes and impacts happen
    _run_both(road, _weave, frames=200)
    assert any(v.crashed for v in road.vehicles)


def test_equal_x_on_a_lane_is_left_to_neighbour_vehicles():
    road = _road("heavy", 5)
    zombies = [v for v in road.vehicles[1:] if v.lane_index[2] == 1]
    zombies[1].position[0] = zombies[0].position[0]  # two zombies side by side in the lane table
    road._build_lane_tables()
    assert 1 in road._tied_lanes
    _run_both(road, _cruise, frames=3)


def test_a_subclass_changing_idm_is_not_batched():
    class Cautious(ZombieVehicle):
        def desired_gap(self, ego_vehicle, front_vehicle=None, projected=True):
            return 2 * super().desired_gap(ego_vehicle, front_vehicle, projected)

    class Coloured(ZombieVehicle):
        pass

    assert ZombieVehicle.batched_act and ZombieVehicle.batched_step
    assert not Cautious.batched_act and Cautious.batched_step
    assert Coloured.batched_act and Coloured.batched_step
    road = _road("heavy", 6)
    v = next(z for z in road.vehicles[1:] if road.neighbour_vehicles(z)[0] is not None)  # IDM sees a leader
    v.__class__ = Cautious
    twin = _unbatched(road)
    road.act()
    twin.act()
    assert _state(road) == _state(twin)
    expected = copy.deepcopy(v)
    expected.__class__ = ZombieVehicle
    ZombieVehicle.act(expected)
    assert v.action["acceleration"] != expected.action["acceleration"]  # the override was used


def test_segment_network_closest_lane_is_highway_envs():
    road = SegmentRoad(3, 1000.0)
    reference = RoadNetwork.straight_road_network(3, start=0.0, length=1000.0, speed_limit=None)
    rng = np.random.default_rng(0)
    ys = [0.0, 4.0, 8.0, 2.0, 6.0, -3.0, 11.0, 4.0 + 1e-12, 7.999999]
    xs = [0.0, 1000.0, -1e-9, 1000.000001, 500.0, *rng.uniform(-50, 1050, size=20)]
    for x in xs:
        for y in ys:
            for heading in (None, 0.0, 0.1, -0.2):
                position = np.array([x, y])
                assert road.network.get_closest_lane_index(position, heading) == reference.get_closest_lane_index(
                    position, heading
                ), (x, y, heading)


def test_beside_test_only_skips_pairs_highway_env_finds_apart():
    """Where ``_beside_test`` says "apart", highway-env's polygon test says (not intersecting, will not
    intersect); over random close pairs, with the gap down to the margin, and it does say so often."""
    road = _road("heavy", 7)
    robot, other = road.robot, road.vehicles[1]
    rng = np.random.default_rng(1)
    skipped = 0
    for _ in range(3000):
        robot.position[:] = (rng.uniform(0, 1000), rng.uniform(0, 8))
        robot.heading = float(rng.choice([0.0, rng.uniform(-0.3, 0.3)]))
        robot.speed = float(rng.uniform(0, 35))
        lateral = float(rng.choice([rng.uniform(-5, 5), 2.0 - 1e-3, 2.0 + 1e-7, 2.0 + 1e-5, 2.1]))
        lateral *= float(rng.choice([-1.0, 1.0]))
        other.position[:] = np.add(robot.position, (rng.uniform(-6, 6), lateral))
        other.speed = float(rng.uniform(0, 35))
        beside = segment_road._beside_test(robot, *robot.position.tolist(), 0.1)
        if beside(other, *other.position.tolist()):
            skipped += 1
            intersecting, will_intersect, _ = robot._is_colliding(other, 0.1)
            assert not intersecting and not will_intersect
    assert skipped > 500
