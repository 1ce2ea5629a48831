"""SegmentRoad.run_frames (a decision's frames with the zombies' state in lists) against the per-frame
``act()`` / ``step(dt)`` it replaces: on deep copies of one road, every vehicle's state and the lane
tables must agree to the bit after every decision, including the cases the lists hand back to
``act`` / ``step`` (equal x on a lane, the robot at a zombie's x, a zombie hit by the robot) and the
ones they handle themselves (wraps, a zombie passing through its leader, the robot between lanes).
"""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest
from test_traffic_batched import _state  # every vehicle's state, floats to the bit

import envs  # noqa: F401
from envs import lane_keeping_frames
from envs.lane_keeping_frames import LaneKeepingFrames
from envs.segment_road import SegmentRoad

FRAMES = 5
DT = 0.1


def _tables(road) -> tuple:
    road._lane_table(0)  # built if not yet
    return (
        {lane: (xs, [id(v) for v in vs]) for lane, (xs, vs) in road._lane_tables.items()},
        [[(x, i, id(v)) for x, i, v in rows] for rows in road._lane_rows],
        list(road._centred),
        set(road._tied_lanes),
    )


def _twin_tables(road, twin) -> tuple:
    """``twin``'s tables with its vehicles named by ``road``'s (ids differ between deep copies)."""
    names = {id(t): id(v) for v, t in zip(road.vehicles, twin.vehicles)}
    lanes, rows, centred, tied = _tables(twin)
    return (
        {lane: (xs, [names[i] for i in ids]) for lane, (xs, ids) in lanes.items()},
        [[(x, i, names[v]) for x, i, v in lane_rows] for lane_rows in rows],
        centred,
        tied,
    )


class _Counted:
    """Counts the frames LaneKeepingFrames.run does (so a test knows the lists were used)."""

    def __init__(self, monkeypatch) -> None:
        self.frames = 0
        run = LaneKeepingFrames.run

        def counted(frames_self, frames, dt):
            done = run(frames_self, frames, dt)
            self.frames += done
            return done

        monkeypatch.setattr(LaneKeepingFrames, "run", counted)


def _decisions(road, command, decisions: int) -> None:
    """``decisions`` x run_frames on ``road`` and x (act, step) on a deep copy; identical after each."""
    twin = copy.deepcopy(road)
    for decision in range(decisions):
        for r in (road, twin):
            command(r.robot, decision)
        road.run_frames(FRAMES, DT)
        for _ in range(FRAMES):
            twin.act()
            twin.step(DT)
        assert _state(road) == _state(twin), f"decision {decision}"
        assert _tables(road) == _twin_tables(road, twin), f"decision {decision}"


def _road(seed: int, preset: str = "heavy", **traffic) -> SegmentRoad:
    env = gym.make("pharos-multilane-v1", config={"traffic": {"preset": preset, **traffic}})
    env.reset(seed=seed)
    return env.unwrapped.road


def _weave(robot, decision):
    """Lane changes left and right (frames between two lanes), speeding up and slowing down."""
    step = {3: -1, 12: 1, 20: 1, 31: -1}.get(decision % 40, 0)
    lane = robot.target_lane_index[2] + step
    robot.command(2.0 if decision % 16 < 8 else -1.5, step if 0 <= lane < len(robot.road.lanes) else 0)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_run_frames_equals_act_and_step_frame_by_frame(seed, monkeypatch):
    counted = _Counted(monkeypatch)
    road = _road(seed)
    x_before = {id(v): v.position[0] for v in road.vehicles}
    _decisions(road, _weave, 120)
    assert counted.frames > 100  # in the lists until the robot hits a zombie (then by act / step)
    assert any(v.position[0] < x_before[id(v)] for v in road.vehicles[1:])  # zombies wrapped


def test_light_and_medium_traffic(monkeypatch):
    counted = _Counted(monkeypatch)
    for preset in ("light", "medium"):
        _decisions(_road(3, preset), _weave, 60)
    assert counted.frames > 0


def test_equal_x_on_a_lane_is_left_to_act_and_step(monkeypatch):
    counted = _Counted(monkeypatch)
    road = _road(5)
    zombies = [v for v in road.vehicles[1:] if v.lane_index[2] == 1]
    zombies[1].position[0] = zombies[0].position[0]  # two zombies side by side in one lane
    road._build_lane_tables()
    _decisions(road, _weave, 1)
    assert counted.frames == 0


def test_the_robot_at_a_zombies_x_is_left_to_act_and_step(monkeypatch):
    counted = _Counted(monkeypatch)
    road = _road(6)
    robot = road.robot
    zombie = next(v for v in road.vehicles[1:] if v.lane_index[2] == robot.lane_index[2] and v.position[0] > 60)
    robot.position[0] = zombie.position[0]  # the lane tables tie the two
    road._build_lane_tables()
    _decisions(road, lambda r, d: r.command(0.0, 0), 1)
    assert counted.frames == 0


def test_a_zombie_hit_by_the_robot_ends_the_lists(monkeypatch):
    counted = _Counted(monkeypatch)
    road = _road(4)
    road.robot.speed = 30.0  # fast into the traffic ahead
    _decisions(road, lambda r, d: r.command(3.0, 0), 30)
    assert any(v.crashed for v in road.vehicles[1:])
    assert counted.frames < 30 * FRAMES


def test_a_zombie_passing_through_its_leader_reorders_the_lane(monkeypatch):
    counted = _Counted(monkeypatch)
    road = _road(7)
    lane = [v for v in road.vehicles[1:] if v.lane_index[2] == 0]
    lane.sort(key=lambda v: v.position[0])
    follower, leader = lane[0], lane[1]
    follower.position[0] = leader.position[0] - 0.5
    follower.speed, leader.speed = 30.0, 0.0  # too fast to stop: it is ahead after one frame
    road._build_lane_tables()
    _decisions(road, lambda r, d: r.command(0.0, 0), 3)
    assert follower.position[0] > leader.position[0]
    assert counted.frames == 3 * FRAMES


def test_lane_changing_zombies_and_subclassed_roads_are_not_for_the_lists(monkeypatch):
    road = _road(8, lane_changes=True, politeness=[0.0, 0.5])
    assert lane_keeping_frames.lane_keeping_frames(road) is None
    counted = _Counted(monkeypatch)
    _decisions(road, _weave, 20)
    assert counted.frames == 0

    class Stepping(SegmentRoad):
        def step(self, dt):
            super().step(dt)

    road = _road(9)
    road.__class__ = Stepping
    _decisions(road, _weave, 5)
    assert counted.frames == 0


def _per_frame_roads(make_road):
    """``make_road`` whose roads run their frames by act / step."""

    def make():
        road = make_road()

        def run_frames(frames, dt):
            for _ in range(frames):
                road.act()
                road.step(dt)

        road.run_frames = run_frames
        return road

    return make


def test_an_env_step_uses_the_lists_and_gives_the_frame_by_frame_trajectory(monkeypatch):
    """Two envs on one seed and one action sequence, one with run_frames replaced by act/step: equal."""
    counted = _Counted(monkeypatch)
    rng = np.random.default_rng(0)
    actions = rng.integers(0, 21, size=300)
    states = []
    for per_frame in (False, True):
        env = gym.make("pharos-multilane-v1", config={"traffic": {"preset": "heavy"}})
        if per_frame:
            env.unwrapped._make_road = _per_frame_roads(env.unwrapped._make_road)
        obs, _ = env.reset(seed=11)
        trace = [obs.tobytes()]
        for a in actions:
            obs, reward, terminated, truncated, _ = env.step(int(a))
            trace.append((obs.tobytes(), float(reward).hex(), _state(env.unwrapped.road)))
            if terminated or truncated:
                obs, _ = env.reset()
                trace.append(obs.tobytes())
        states.append(trace)
    assert states[0] == states[1]
    assert counted.frames > 0
