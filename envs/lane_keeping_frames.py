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
from bisect import bisect_left, bisect_right
from itertools import pairwise


def lane_keeping_frames(road) -> LaneKeepingFrames | None:
    """The frames of ``road``'s next decision in lists, if every vehicle but the robot is a zombie that
    ``SegmentRoad.act`` / ``step`` would do in batch all through it (a lane-keeping IDM zombie on its
    lane's centre line, parallel to it, not crashed); None if any is not, or the road does something
    these frames do not (history, speed limits)."""
    robot = road.robot
    if robot is None or road.record_history or any(lane.speed_limit is not None for lane in road.lanes):
        return None
    frames = LaneKeepingFrames(road)
    return frames if frames.zombies is not None else None


def _idm_params(v) -> tuple:
    """What ``SegmentRoad.act`` / ``step`` read of zombie ``v`` besides its state, in ``_lane_frame``'s order."""
    target = v.target_speed
    target = target if target > 1e-2 else -target if target < -1e-2 else 1e-2  # abs(utils.not_zero(target))
    limit = v.ACC_MAX
    return (
        target,
        v.COMFORT_ACC_MAX,
        v.DELTA,
        v.DISTANCE_WANTED,
        v.TIME_WANTED,
        2 * v._sqrt_ab,
        limit,
        -limit,
        v.MIN_SPEED,
        v.MAX_SPEED,
    )


class LaneKeepingFrames:
    """The zombies of ``road`` in lists, for frames of ``run``; ``zombies`` None if one is not for them."""

    def __init__(self, road) -> None:
        vehicles = road.vehicles
        robot = road.robot
        self.road = road
        self.robot = robot
        r = self.robot_index = vehicles.index(robot)
        self.acted = False
        self.frames_done = 0
        self.dt = 0.0
        self.clean = True  # every lane's zombies strictly sorted by x
        positions = [v.position.tolist() for v in vehicles]
        xs = self.xs = [p[0] for p in positions]
        ys = self.ys = [p[1] for p in positions]
        centres = road.lane_centres
        lane_ids = [v.lane_index[2] for v in vehicles]
        if not all(
            getattr(v, "batched_act", False)
            and getattr(v, "batched_step", False)
            and not v.crashed
            and v.impact is None
            and not v.enable_lane_change
            and v.heading == 0.0
            and v.lane_index == v.target_lane_index
            and y == centres[lane_id]
            for v, y, lane_id in zip(vehicles, ys, lane_ids)
            if v is not robot
        ):
            self.zombies = None
            return
        zombies = self.zombies = [i for i in range(len(vehicles)) if i != r]
        self.speeds = [v.speed for v in vehicles]  # the robot's is read from it when needed
        timers = [getattr(v, "timer", 0.0) for v in vehicles]
        self.timer_types = [type(t) for t in timers]  # highway-env's are numpy floats: the same IEEE sums
        self.timers = [float(t) for t in timers]
        self.params = [None if v is robot else _idm_params(v) for v in vehicles]
        self.accelerations = [0.0] * len(vehicles)
        self.orders: list[list[int]] = [[] for _ in road.lanes]
        for i in sorted(zombies, key=xs.__getitem__):  # stable: equal x in index order, as (x, index)
            self.orders[lane_ids[i]].append(i)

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
                order.sort(key=xs.__getitem__)  # equal x are not for these lists: their order does not matter
                ok = ok and all(xs[a] < xs[b] for a, b in pairwise(order))
        self.clean = ok
        return ok

    def _robot_places(self) -> dict[int, int] | None:
        """For each lane the robot is on (``SegmentRoad._build_lane_tables``' rule), its place in that lane's
        order by x; None if it shares an x with a zombie there (the lane tables would have a tie)."""
        road, xs = self.road, self.xs
        x, y = self.robot.position.tolist()
        own = self.robot.lane_index[2]
        places = {}
        for lane_id in (own,) if y == road.lane_centres[own] else road.lanes_at(y):
            order = self.orders[lane_id]
            k = bisect_left(order, x, key=xs.__getitem__)
            if k < len(order) and xs[order[k]] == x:
                return None
            places[lane_id] = k
        return places

    def _frame(self, dt: float) -> bool | None:
        """One frame: ``SegmentRoad.act`` then ``step``. True: the next frame is one for these lists too;
        False: it is not (equal x on a lane, a zombie hit); None: nothing done, this frame is not."""
        places = self._robot_places()
        if places is None:
            return None
        # in each of its lanes, the zombie just behind the robot (-1: none), whose front vehicle it is
        behind = {lane_id: self.orders[lane_id][k - 1] if k else -1 for lane_id, k in places.items()}
        road, robot, r = self.road, self.robot, self.robot_index
        robot.act()
        self.acted = True
        self.dt = dt
        # The robot as the zombie behind it sees it, before its step: x, and speed x cos(heading
        # difference) (a zombie's heading is +-0, so the difference is the robot's heading, or +-0).
        robot_x, _ = robot.position.tolist()
        heading = robot.heading
        robot_front = (robot_x, robot.speed * (1.0 if heading == 0.0 else math.cos(heading)))
        robot.step(dt)
        x, y = robot.position.tolist()
        self.xs[r] = x
        self.ys[r] = y
        reach, _ = road._collision_reach(robot, dt)
        # every zombie that can touch the robot: |dx| <= its reach + a half diagonal (+ 1 m for rounding)
        half = reach + road._max_diagonal / 2 + 1.0
        ordered = True
        for lane_id, order in enumerate(self.orders):
            ordered = self._lane_frame(order, behind.get(lane_id, -1), robot_front, dt) and ordered
        self.frames_done += 1
        if max(self.xs) > road.length:
            self._wrap()
            ordered = False  # a wrapped zombie goes to the back of its lane
        near = self._near(x - half, x + half) if ordered else None  # None: the collision test looks at all
        hit = self._collisions(dt, reach, near)
        return (ordered or self._ordered()) and not hit

    def _near(self, low: float, high: float) -> list[int]:
        """The zombies with low < x < high (each lane's order sorted by x)."""
        key = self.xs.__getitem__
        near = []
        for order in self.orders:
            start = bisect_right(order, low, key=key)
            end = bisect_left(order, high, lo=start, key=key)
            if start < end:
                near += order[start:end]
        return near

    def _lane_frame(self, order, robot_behind, robot_front, dt) -> bool:
        """One lane's zombies, front to back: ``SegmentRoad.act``'s IDM (the front vehicle the next in the
        lane, or the robot for zombie ``robot_behind``), then ``step``'s straight Euler step (a zombie's
        front is done first, from the values it had before; the timers are advanced by ``_write_back``).
        False if the lane's order changed.

        The front's speed is multiplied by cos of the heading difference as in ``SegmentRoad.act``: for a
        zombie front both headings are +-0, the factor 1.0, and ``speed * 1.0`` is ``speed``; for the robot,
        ``robot_front`` holds the product."""
        xs, speeds, params, accelerations = self.xs, self.speeds, self.params, self.accelerations
        front_x = None
        front_speed = 0.0
        ahead_x = math.inf  # the stepped x of the zombie ahead
        ordered = True
        for i in reversed(order):
            target, a_max, delta, distance_wanted, time_wanted, two_sqrt_ab, limit, neg_limit, min_speed, max_speed = (
                params[i]
            )
            x = xs[i]
            speed = speeds[i]
            acceleration = a_max * (1.0 - ((0.0 if 0.0 > speed else speed) / target) ** delta)
            if i == robot_behind:
                front_x, front_speed = robot_front
            if front_x is not None:
                d = front_x - x
                d = d if d > 1e-2 or d < -1e-2 else (1e-2 if d >= 0 else -1e-2)  # utils.not_zero
                dv = speed - front_speed
                gap = distance_wanted + speed * time_wanted + speed * dv / two_sqrt_ab
                acceleration -= a_max * (gap / d) ** 2
            acceleration = neg_limit if acceleration < neg_limit else limit if acceleration > limit else acceleration
            accelerations[i] = acceleration
            front_x = x
            front_speed = speed
            if not min_speed <= speed <= max_speed:  # segment_road.speed_bounded
                if speed > max_speed:
                    acceleration = min(acceleration, max_speed - speed)
                elif speed < min_speed:
                    acceleration = max(acceleration, min_speed - speed)
            x += speed * dt
            xs[i] = x
            speeds[i] = speed + acceleration * dt
            if not x < ahead_x:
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

    def _collisions(self, dt: float, reach: float, near: list[int] | None) -> bool:
        """``SegmentRoad._robot_collisions`` for the zombies of ``near`` within its reach of the robot (its
        own test, first here: most frames none is; every zombie not in ``near`` is beyond it; None: test
        all), each written back first; True if one is hit."""
        vehicles, xs, ys = self.road.vehicles, self.xs, self.ys
        if near is not None:
            r = self.robot_index
            x, y = xs[r], ys[r]
            touching = []
            for j in near:
                radius = reach + float(vehicles[j].diagonal) / 2
                dx = xs[j] - x
                dy = ys[j] - y
                if dx * dx + dy * dy <= radius * radius:
                    touching.append(j)
            if not touching:
                return False
            near = sorted(touching)
        speeds = self.speeds
        synced: list[int] = []

        def sync(j: int) -> None:
            other = vehicles[j]
            other.position[0] = xs[j]
            other.speed = speeds[j]
            synced.append(j)

        self.road._robot_collisions(self.robot, dt, xs, ys, sync, near)
        return any(vehicles[j].crashed or vehicles[j].impact is not None for j in synced)

    def _write_back(self) -> None:
        """The zombies' state onto the vehicles; the road's lane tables for the next frame."""
        vehicles = self.road.vehicles
        xs, speeds, timers, accelerations = self.xs, self.speeds, self.timers, self.accelerations
        frames, dt = self.frames_done, self.dt
        for i in self.zombies:
            v = vehicles[i]
            v.position[0] = xs[i]
            v.speed = speeds[i]
            if self.acted:
                timer = timers[i]
                for _ in range(frames):  # ZombieVehicle.step's timer += dt, frame by frame
                    timer += dt
                v.timer = self.timer_types[i](timer)
                action = v.action
                action["steering"] = 0.0
                action["acceleration"] = accelerations[i]
        self._lane_tables()

    def _lane_tables(self) -> None:
        """The road's lane tables of the vehicles' positions now: from the lanes' orders and the robot's
        places (what ``_build_lane_tables`` sorts its way to), or by it if two share an x."""
        road, vehicles, xs = self.road, self.road.vehicles, self.xs
        places = self._robot_places() if self.clean else None
        if places is None:
            road._build_lane_tables(list(zip(xs, self.ys)))
            return
        r = self.robot_index
        rows = []
        for lane_id, order in enumerate(self.orders):
            k = places.get(lane_id)
            sequence = order if k is None else [*order[:k], r, *order[k:]]
            rows.append(list(zip(map(xs.__getitem__, sequence), sequence, map(vehicles.__getitem__, sequence))))
        centred = [True] * len(vehicles)
        centred[r] = self.ys[r] == road.lane_centres[self.robot.lane_index[2]]
        road._set_lane_tables(rows, centred, tied=set())
