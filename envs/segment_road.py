"""The Pharos/R highway segment: a highway-env ``Road`` of straight parallel lanes along +x.

Overrides, all for speed on a straight road and with highway-env's semantics:
- ``neighbour_vehicles``: 1-D search on x (a vehicle is in a lane when within half a lane width
  plus 1 m of its centre, ``AbstractLane.on_lane(margin=1)``), no projection on every lane; by
  bisection in per-lane lists sorted by x, built once per physics frame (positions only change in
  ``step``), with the linear search's tie rules, so the answers are the same vehicles;
- ``step``: after highway-env's vehicle steps, zombies past the end wrap to the start, and only the
  robot's collisions are checked (highway-fast-v0 also skips zombie-zombie collisions).
"""

from __future__ import annotations

import math
from bisect import bisect_left

from highway_env.road.lane import StraightLane
from highway_env.road.road import Road, RoadNetwork


class SegmentRoad(Road):
    """``lanes_count`` lanes of ``length`` metres; lane i is centred at y = i * 4 m (lane 0 is leftmost)."""

    def __init__(self, lanes_count: int, length: float, np_random=None, record_history: bool = False) -> None:
        # speed_limit=None: the speed limit is the robot's reward rule, not a cap on IDM desired speeds.
        network = RoadNetwork.straight_road_network(lanes_count, start=0.0, length=length, speed_limit=None)
        super().__init__(network=network, np_random=np_random, record_history=record_history)
        self.lanes = network.graph["0"]["1"]
        self.lane_width = float(StraightLane.DEFAULT_WIDTH)
        self.lane_centres = [float(lane.start[1]) for lane in self.lanes]
        self.length = float(length)
        self.robot = None
        self._on_lane_half_width = self.lane_width / 2 + 1.0
        self._lane_tables: dict[int, tuple[list[float], list]] = {}
        self._tables_for = -1  # len(self.vehicles) the tables were built for; -1: none built

    def _lane_table(self, lane_id: int) -> tuple[list[float], list]:
        """(x positions, vehicles) of the vehicles on lane ``lane_id``, sorted by x then list order."""
        if self._tables_for != len(self.vehicles):
            self._lane_tables = {}
            self._tables_for = len(self.vehicles)
        table = self._lane_tables.get(lane_id)
        if table is None:
            centre = self.lane_centres[lane_id]
            half_width = self._on_lane_half_width
            rows = sorted(
                (float(v.position[0]), i, v)
                for i, v in enumerate(self.vehicles)
                if not abs(v.position[1] - centre) > half_width
            )
            table = ([row[0] for row in rows], [row[2] for row in rows])
            self._lane_tables[lane_id] = table
        return table

    def lane_id_at(self, y: float) -> int:
        """Closest lane to lateral position y; ties go to the lower id, as ``get_closest_lane_index``."""
        lane_id = math.ceil(y / self.lane_width - 0.5)
        return 0 if lane_id < 0 else min(lane_id, len(self.lanes) - 1)

    def neighbour_vehicles(self, vehicle, lane_index=None):
        """(preceding, following) vehicle of ``vehicle`` in a lane, as ``Road.neighbour_vehicles``.

        Preceding: the nearest at x >= the vehicle's (of equal x, the last in ``self.vehicles``);
        following: the nearest at x < it (of equal x, the first), the vehicle itself excluded.
        """
        lane_index = lane_index or vehicle.lane_index
        xs, vs = self._lane_table(lane_index[2])
        s = vehicle.position[0]
        i = bisect_left(xs, s)
        n = len(xs)
        v_front = None
        j = i
        while j < n and vs[j] is vehicle:
            j += 1
        if j < n:
            s_front = xs[j]
            v_front = vs[j]
            j += 1
            while j < n and xs[j] == s_front:
                if vs[j] is not vehicle:
                    v_front = vs[j]
                j += 1
        v_rear = None
        k = i - 1
        if k >= 0:
            s_rear = xs[k]
            while k > 0 and xs[k - 1] == s_rear:
                k -= 1
            v_rear = vs[k]
        return v_front, v_rear

    def step(self, dt: float) -> None:
        for vehicle in self.vehicles:
            vehicle.step(dt)
        robot = self.robot
        for vehicle in self.vehicles:
            if vehicle is not robot and vehicle.position[0] > self.length:
                self._wrap(vehicle)
        if robot is not None:
            self._robot_collisions(robot, dt)
        self._tables_for = -1  # positions moved: rebuild the lane tables on the next query

    def _wrap(self, zombie) -> None:
        """Move a zombie that passed the end back to the start, far enough behind any vehicle in its lane
        (the robot included) that it can stop behind it with its maximum IDM braking."""
        new_x = zombie.position[0] - self.length
        clearance = zombie.speed**2 / (2 * zombie.ACC_MAX) + zombie.DISTANCE_WANTED + zombie.LENGTH
        lane_centre = self.lane_centres[zombie.lane_index[2]]
        # Each vehicle pushes the zombie back at most once: after being placed exactly `clearance`
        # behind a vehicle, rounding can make `ahead` come out a hair below `clearance` again, and
        # without this the loop would push it to the same place forever.
        pushed: set[int] = set()
        moved = True
        while moved:
            moved = False
            for other in self.vehicles:
                if (
                    other is zombie
                    or id(other) in pushed
                    or abs(other.position[1] - lane_centre) > self._on_lane_half_width
                ):
                    continue
                ahead = other.position[0] - new_x
                if -other.LENGTH < ahead < clearance:
                    new_x = other.position[0] - clearance
                    pushed.add(id(other))
                    moved = True
        zombie.position[0] = new_x

    def _robot_collisions(self, robot, dt: float) -> None:
        """highway-env's ``handle_collisions`` for robot/zombie pairs close enough to touch this frame."""
        reach = robot.diagonal / 2 + robot.speed * dt
        x, y = robot.position
        for other in self.vehicles:
            if other is robot:
                continue
            r = reach + other.diagonal / 2
            dx = other.position[0] - x
            dy = other.position[1] - y
            if dx * dx + dy * dy <= r * r:
                robot.handle_collisions(other, dt)


def track_lane(vehicle) -> None:
    """``Vehicle.on_state_update`` for a straight segment: the lane index from the lateral position
    (no search over every lane of the network), and highway-env's history when it records one."""
    road = vehicle.road
    lane_id = road.lane_id_at(vehicle.position[1])
    if lane_id != vehicle.lane_index[2]:
        vehicle.lane_index = (vehicle.lane_index[0], vehicle.lane_index[1], lane_id)
        vehicle.lane = road.lanes[lane_id]
    if road.record_history:
        vehicle.history.appendleft(vehicle.create_from(vehicle))
