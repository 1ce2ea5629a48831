"""A decision's frames on a ``SegmentRoad`` whose zombies all keep their lanes, with their state in lists.

``SegmentRoad.act`` / ``step`` do such zombies in batch, but each frame they read every zombie's
attributes and numpy position, write them back and rebuild the lane tables. Here, for the frames of
one decision, the zombies' positions, speeds, timers and accelerations live in plain lists and each
lane's zombies in an x-sorted list of indices; the robot still acts and steps itself. The float
operations are those of ``SegmentRoad.act`` / ``step`` in the same order, so the trajectories are
the same to the bit (tests/envs/test_traffic_frames.py). The vehicles get their state back when the
frames end, and, for what reads them, before: all zombies before a wrap, a close pair before the
robot's collision test. A frame the lists do not model (two equal x on a lane, a zombie hit by the
robot) ends the run early: the road's tables are rebuilt and the remaining frames are left to
``act`` / ``step``.
"""

from __future__ import annotations

import math
from bisect import bisect_left
from itertools import pairwise


def lane_keeping_zombies(road) -> list[int] | None:
    """Indices in ``road.vehicles`` of every vehicle but the robot, if each is a zombie that
    ``SegmentRoad.act`` / ``step`` would do in batch all through a decision (a lane-keeping IDM zombie
    on its lane's centre line, parallel to it, not crashed); None if any is not, or the road does
    something these frames do not (a subclass, history, speed limits)."""
    robot = road.robot
    if robot is None or road.record_history or any(lane.speed_limit is not None for lane in road.lanes):
        return None
    centres = road.lane_centres
    zombies = []
    for i, v in enumerate(road.vehicles):
        if v is robot:
            continue
        if not (
            getattr(v, "batched_act", False)
            and getattr(v, "batched_step", False)
            and not v.crashed
            and v.impact is None
            and not v.enable_lane_change
            and v.heading == 0.0
            and v.lane_index == v.target_lane_index
            and v.position[1] == centres[v.lane_index[2]]
        ):
            return None
        zombies.append(i)
    return zombies


class LaneKeepingFrames:
    """The zombies of ``road`` (``lane_keeping_zombies``) in lists, for frames of ``run``."""

    def __init__(self, road, zombies: list[int]) -> None:
        vehicles = road.vehicles
        self.road = road
        self.robot = road.robot
        self.robot_index = vehicles.index(road.robot)
        self.zombies = zombies
        positions = [v.position.tolist() for v in vehicles]
        self.xs = [p[0] for p in positions]
        self.ys = [p[1] for p in positions]
        self.speeds = [v.speed for v in vehicles]
        timers = [getattr(v, "timer", 0.0) for v in vehicles]
        self.timer_types = [type(t) for t in timers]  # highway-env's are numpy floats: the same IEEE sums
        self.timers = [float(t) for t in timers]
        self.acted = False
        self.accelerations = [0.0] * len(vehicles)
        self.headings = [v.heading for v in vehicles]
        self.params: list[tuple | None] = [None] * len(vehicles)
        lanes: list[list[int]] = [[] for _ in road.lanes]
        for i in zombies:
            v = vehicles[i]
            target = v.target_speed
            # abs(utils.not_zero(target)), as SegmentRoad.act
            target = target if target > 1e-2 else -target if target < -1e-2 else 1e-2
            self.params[i] = (
                target,
                v.COMFORT_ACC_MAX,
                v.DELTA,
                v.DISTANCE_WANTED,
                v.TIME_WANTED,
                2 * v._sqrt_ab,
                v.ACC_MAX,
                v.MIN_SPEED,
                v.MAX_SPEED,
            )
            lanes[v.lane_index[2]].append(i)
        xs = self.xs
        self.orders = [sorted(lane, key=lambda i: (xs[i], i)) for lane in lanes]

    def run(self, frames: int, dt: float) -> int:
        """Up to ``frames`` frames of (act, step); how many were done (the vehicles and the road's
        lane tables then hold their state, as after that many ``act()`` / ``step(dt)``)."""
        done = 0
        if self._ordered():
            while done < frames:
                more = self._frame(dt)
                if more is None:  # the robot at a zombie's x: SegmentRoad.act asks neighbour_vehicles
                    break
                done += 1
                if not more:
                    break
        self._write_back()
        return done

    def _ordered(self) -> bool:
        """Each lane's zombies sorted by (x, index); False when two on a lane share an x."""
        xs = self.xs
        ok = True
        for order in self.orders:
            if any(not xs[a] < xs[b] for a, b in pairwise(order)):
                order.sort(key=lambda i: (xs[i], i))
                ok = ok and all(xs[a] < xs[b] for a, b in pairwise(order))
        return ok

    def _behind_robot(self) -> dict[int, int] | None:
        """For each lane the robot is on (``SegmentRoad._build_lane_tables``' rule), the place in that
        lane's order of the zombie just behind it (-1: none), whose front vehicle it is; None if it
        shares an x with a zombie there (the lane tables would have a tie)."""
        road, xs = self.road, self.xs
        x, y = self.robot.position.tolist()
        own = self.robot.lane_index[2]
        behind = {}
        for lane_id in (own,) if y == road.lane_centres[own] else road.lanes_at(y):
            order = self.orders[lane_id]
            k = bisect_left(order, x, key=xs.__getitem__)
            if k < len(order) and xs[order[k]] == x:
                return None
            behind[lane_id] = k - 1
        return behind

    def _frame(self, dt: float) -> bool | None:
        """One frame: ``SegmentRoad.act`` then ``step``. True: the next frame is one for these lists too;
        False: it is not (equal x on a lane, a zombie hit); None: nothing done, this frame is not."""
        behind = self._behind_robot()
        if behind is None:
            return None
        road, robot, r = self.road, self.robot, self.robot_index
        robot.act()
        self.acted = True
        x0, _ = robot.position.tolist()
        robot_front = (x0, robot.speed, robot.heading)  # as the zombies behind it see it (before its step)
        robot.step(dt)
        x, y = robot.position.tolist()
        self.xs[r] = x
        self.ys[r] = y
        _, far = road._collision_reach(robot, dt)
        near: list[int] | None = []
        ordered = True
        for lane_id, order in enumerate(self.orders):
            ordered = self._lane_frame(order, behind.get(lane_id, -2), robot_front, dt, x, far, near) and ordered
        if max(self.xs) > road.length:
            self._wrap()
            near = None  # positions moved: the collision test looks at every vehicle
            ordered = False  # a wrapped zombie goes to the back of its lane
        hit = self._collisions(dt, near)
        return (ordered or self._ordered()) and not hit

    def _lane_frame(self, order, robot_behind, robot_front, dt, robot_x, far, near) -> bool:
        """One lane's zombies, front to back: ``SegmentRoad.act``'s IDM (the front vehicle the next in the
        lane, or the robot for the zombie at ``robot_behind``), then ``step``'s straight Euler step
        (each zombie's front is done first, from the values it had before); zombies within ``far`` of
        ``robot_x`` after the step go to ``near``. False if the lane's order changed."""
        xs, speeds, timers, headings = self.xs, self.speeds, self.timers, self.headings
        params, accelerations = self.params, self.accelerations
        front = None
        ahead_x = None  # the stepped x of the zombie ahead
        ordered = True
        for k in range(len(order) - 1, -1, -1):
            i = order[k]
            target, a_max, delta, distance_wanted, time_wanted, two_sqrt_ab, limit, min_speed, max_speed = params[i]
            x, speed, heading = xs[i], speeds[i], headings[i]
            acceleration = a_max * (1.0 - ((0.0 if 0.0 > speed else speed) / target) ** delta)
            if k == robot_behind:
                front = robot_front
            if front is not None:
                front_x, front_speed, front_heading = front
                d = front_x - x
                d = d if d > 1e-2 or d < -1e-2 else (1e-2 if d >= 0 else -1e-2)  # utils.not_zero
                relative = front_heading - heading
                dv = speed - front_speed * (1.0 if relative == 0.0 else math.cos(relative))  # cos(+-0) = 1
                gap = distance_wanted + speed * time_wanted + speed * dv / two_sqrt_ab
                acceleration -= a_max * (gap / d) ** 2
            acceleration = -limit if acceleration < -limit else limit if acceleration > limit else acceleration
            accelerations[i] = acceleration
            front = (x, speed, heading)
            timers[i] += dt
            if not min_speed <= speed <= max_speed:  # segment_road.speed_bounded
                if speed > max_speed:
                    acceleration = min(acceleration, max_speed - speed)
                elif speed < min_speed:
                    acceleration = max(acceleration, min_speed - speed)
            x += speed * dt
            xs[i] = x
            speeds[i] = speed + acceleration * dt
            dx = x - robot_x
            if not (dx > far or dx < -far):
                near.append(i)
            if ahead_x is not None and not x < ahead_x:
                ordered = False
            ahead_x = x
        return ordered

    def _wrap(self) -> None:
        """``SegmentRoad.step``'s wraps, on the vehicles (positions and speeds written back first: ``_wrap``
        reads them)."""
        road, vehicles, xs, speeds = self.road, self.road.vehicles, self.xs, self.speeds
        for i in self.zombies:
            vehicles[i].position[0] = xs[i]
            vehicles[i].speed = speeds[i]
        length = road.length
        for j, x in enumerate(xs):
            if x > length and j != self.robot_index:
                road._wrap(vehicles[j])
                xs[j] = float(vehicles[j].position[0])

    def _collisions(self, dt: float, near: list[int] | None) -> bool:
        """``SegmentRoad._robot_collisions`` (for the zombies in ``near`` only: every other one is beyond
        its reach; None: all), each close zombie written back first; True if one is hit."""
        if near is not None and not near:
            return False
        vehicles, xs, speeds = self.road.vehicles, self.xs, self.speeds
        synced: list[int] = []

        def sync(j: int) -> None:
            other = vehicles[j]
            other.position[0] = xs[j]
            other.speed = speeds[j]
            synced.append(j)

        self.road._robot_collisions(self.robot, dt, xs, self.ys, sync, None if near is None else sorted(near))
        return any(vehicles[j].crashed or vehicles[j].impact is not None for j in synced)

    def _write_back(self) -> None:
        """The zombies' state onto the vehicles; the road's lane tables for the next frame."""
        vehicles = self.road.vehicles
        xs, speeds, timers, accelerations = self.xs, self.speeds, self.timers, self.accelerations
        for i in self.zombies:
            v = vehicles[i]
            v.position[0] = xs[i]
            v.speed = speeds[i]
            if self.acted:
                v.timer = self.timer_types[i](timers[i])
                action = v.action
                action["steering"] = 0.0
                action["acceleration"] = accelerations[i]
        self.road._build_lane_tables(list(zip(xs, self.ys)))
