"""The Pharos/R highway segment: a highway-env ``Road`` of straight parallel lanes along +x.

Overrides, all for speed on a straight road and with highway-env's semantics (the same vehicles,
the same float operations in the same order, so the same trajectories to the bit:
tests/envs/test_traffic_digest.py, tests/envs/test_traffic_batched.py):
- ``neighbour_vehicles``: 1-D search on x (a vehicle is in a lane when within half a lane width
  plus 1 m of its centre, ``AbstractLane.on_lane(margin=1)``), no projection on every lane; by
  bisection in per-lane lists sorted by x, built once per physics frame (positions only change in
  ``step``), with the linear search's tie rules, so the answers are the same vehicles;
- ``act``: the zombies that keep their lane (most of heavy traffic) are done in one pass over the
  lane tables, front vehicle = next entry, instead of a neighbour search and four method calls each
  (issue 12: about 38 zombies x 5 frames per step);
- ``step``: the zombies' straight-ahead Euler step inline, then zombies past the end wrap to the
  start, and only the robot's collisions are checked (highway-fast-v0 also skips zombie-zombie
  collisions);
- ``run_frames``: a decision's frames at once when every zombie keeps its lane, with the zombies'
  state in lists (envs/lane_keeping_frames.py, tests/envs/test_traffic_frames.py);
- ``SegmentNetwork.get_closest_lane_index``: a vehicle created on a lane's centre line is on that lane.
"""

from __future__ import annotations

import math
from bisect import bisect_left

from highway_env.road.lane import StraightLane
from highway_env.road.road import Road, RoadNetwork
from highway_env.vehicle.kinematics import Vehicle
from highway_env.vehicle.objects import RoadObject

from envs.lane_keeping_frames import lane_keeping_frames


class SegmentNetwork(RoadNetwork):
    """highway-env's straight road network (lanes "0" -> "1" along +x, 4 m apart from y = 0).

    ``get_closest_lane_index`` of a position on a lane's centre line inside the segment, heading
    along +x (where every zombie and the robot start), answers that lane without projecting on every
    lane: its distance is 0 and every other lane's at least 4 m, so highway-env's argmin is it.
    """

    def get_closest_lane_index(self, position, heading=None):
        lanes = self.graph.get("0", {}).get("1", [])
        if len(self.graph) == 1 and len(self.graph["0"]) == 1 and (heading is None or heading == 0.0):
            x, y = float(position[0]), float(position[1])
            lane_id = round(y / StraightLane.DEFAULT_WIDTH)
            if 0 <= lane_id < len(lanes):
                lane = lanes[lane_id]
                if (
                    isinstance(lane, StraightLane)
                    and y == lane.start[1] == lane.end[1]
                    and lane.start[0] == 0.0
                    and 0.0 <= x <= lane.end[0]
                ):
                    return ("0", "1", lane_id)
        return super().get_closest_lane_index(position, heading)


_FRAMES_USE = (
    "act",
    "step",
    "_wrap",
    "_robot_collisions",
    "_collision_reach",
    "_build_lane_tables",
    "_set_lane_tables",
    "lanes_at",
    "lane_id_at",
)
"""What ``LaneKeepingFrames`` does or calls in ``SegmentRoad``'s place: a subclass overriding any runs the
frames by ``act`` / ``step``."""


class SegmentRoad(Road):
    """``lanes_count`` lanes of ``length`` metres; lane i is centred at y = i * 4 m (lane 0 is leftmost)."""

    def __init__(self, lanes_count: int, length: float, np_random=None, record_history: bool = False) -> None:
        # speed_limit=None: the speed limit is the robot's reward rule, not a cap on IDM desired speeds.
        network = RoadNetwork.straight_road_network(
            lanes_count, start=0.0, length=length, speed_limit=None, net=SegmentNetwork()
        )
        super().__init__(network=network, np_random=np_random, record_history=record_history)
        self.lanes = network.graph["0"]["1"]
        self.lane_width = float(StraightLane.DEFAULT_WIDTH)
        self.lane_centres = [float(lane.start[1]) for lane in self.lanes]
        self.length = float(length)
        self.robot = None
        self._on_lane_half_width = self.lane_width / 2 + 1.0
        self._lane_tables: dict[int, tuple[tuple[float, ...], tuple]] = {}
        self._tied_lanes: set[int] = set()  # lanes whose table has two equal x
        self._tables_for = -1  # len(self.vehicles) the tables were built for; -1: none built
        self._max_diagonal = 0.0  # the longest vehicle diagonal [m], for _robot_collisions' pre-check
        self._diagonals_for = -1  # len(self.vehicles) it was found for

    def _lane_table(self, lane_id: int) -> tuple[tuple[float, ...], tuple]:
        """(x positions, vehicles) of the vehicles on lane ``lane_id``, sorted by x then list order."""
        if self._tables_for != len(self.vehicles):
            self._build_lane_tables()
        return self._lane_tables[lane_id]

    def _build_lane_tables(self, positions: list | None = None) -> None:
        """Every lane's table in one pass over the vehicles (at ``positions``, each vehicle's [x, y]: what
        ``step`` has just computed; None: read them). A vehicle is on a lane when within half a lane width
        + 1 m of its centre; lanes are 4 m apart, so one on its lane's centre line is on no other lane,
        and any other only on the closest lane or its two neighbours (each tested exactly)."""
        centres = self.lane_centres
        rows: list[list] = [[] for _ in centres]
        vehicles = self.vehicles
        if positions is None:
            positions = [v.position.tolist() for v in vehicles]
        own = [v.lane_index[2] for v in vehicles]
        centred = [p[1] == centres[lane_id] for p, lane_id in zip(positions, own)]
        for i, (x, y) in enumerate(positions):
            if centred[i]:
                rows[own[i]].append((x, i, vehicles[i]))
                continue
            for lane_id in self.lanes_at(y):
                rows[lane_id].append((x, i, vehicles[i]))
        for lane_rows in rows:
            lane_rows.sort()
        self._set_lane_tables(rows, centred)

    def _set_lane_tables(self, rows: list[list], centred: list[bool], tied: set[int] | None = None) -> None:
        """The frame's lane tables from each lane's (x, index, vehicle) rows, sorted, and whether each vehicle
        is on its lane's centre line; ``tied``: the lanes with two equal x, if known."""
        self._lane_tables = {}
        for lane_id, lane_rows in enumerate(rows):
            xs, _, vs = zip(*lane_rows) if lane_rows else ((), (), ())
            self._lane_tables[lane_id] = (xs, vs)
        if tied is None:
            tied = {lane_id for lane_id, (xs, _) in self._lane_tables.items() if len(set(xs)) < len(xs)}
        self._tied_lanes = tied
        self._lane_rows = rows
        self._centred = centred
        self._tables_for = len(self.vehicles)

    def lanes_at(self, y: float) -> list[int]:
        """The lanes a vehicle at lateral position y is on (``AbstractLane.on_lane(margin=1)``): within half
        a lane width + 1 m of the centre; lanes are 4 m apart, so only the closest lane or its neighbours."""
        centres = self.lane_centres
        half_width = self._on_lane_half_width
        closest = self.lane_id_at(y)
        return [
            lane_id
            for lane_id in range(max(closest - 1, 0), min(closest + 1, len(centres) - 1) + 1)
            if not abs(y - centres[lane_id]) > half_width
        ]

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

    def act(self) -> None:
        """``Road.act``: every vehicle acts on the frame's state (positions change only in ``step``).

        A zombie with ``batched_act``, not crashed, not changing lanes by MOBIL, driving on its target
        lane's centre line parallel to it (so ``follow`` steers 0 and has one IDM term), on a road
        without speed limits, is done here, lane by lane, instead of by its ``act()``: its front vehicle
        is the next entry of its lane's table, which is what ``neighbour_vehicles`` returns when no two x on that lane
        are equal (else it is asked), and the IDM acceleration is ``ZombieVehicle.acceleration`` +
        ``desired_gap``: the same float operations in the same order, so the same bits.
        """
        if self._tables_for != len(self.vehicles):
            self._build_lane_tables()
        vehicles = self.vehicles
        if all(lane.speed_limit is None for lane in self.lanes):
            batched = [
                centred
                and getattr(v, "batched_act", False)
                and not v.crashed
                and not v.enable_lane_change
                and v.heading == 0.0
                and v.lane_index == v.target_lane_index
                for v, centred in zip(vehicles, self._centred)
            ]
        else:  # IDM would cap the desired speed at the limit: leave it to ZombieVehicle.acceleration
            batched = [False] * len(vehicles)
        for v, plain in zip(vehicles, batched):
            if not plain:
                v.act()
        for lane_id, rows in enumerate(self._lane_rows):
            tied = lane_id in self._tied_lanes
            last = len(rows) - 1
            for k, (x, i, v) in enumerate(rows):
                if not batched[i]:
                    continue
                if tied:
                    v.follow(*self.neighbour_vehicles(v, v.lane_index))
                    continue
                speed = v.speed
                target = v.target_speed
                # abs(utils.not_zero(target)), compared rather than abs()'d: the same value, NaN included
                target = target if target > 1e-2 else -target if target < -1e-2 else 1e-2
                a_max = v.COMFORT_ACC_MAX
                acceleration = a_max * (1.0 - ((0.0 if 0.0 > speed else speed) / target) ** v.DELTA)
                if k < last:
                    front_x, _, front = rows[k + 1]
                    d = front_x - x
                    d = d if d > 1e-2 or d < -1e-2 else (1e-2 if d >= 0 else -1e-2)  # utils.not_zero
                    relative = front.heading - v.heading
                    dv = speed - front.speed * (1.0 if relative == 0.0 else math.cos(relative))  # cos(+-0) = 1
                    gap = v.DISTANCE_WANTED + speed * v.TIME_WANTED + speed * dv / (2 * v._sqrt_ab)
                    acceleration -= a_max * (gap / d) ** 2
                limit = v.ACC_MAX
                action = v.action
                action["steering"] = 0.0
                action["acceleration"] = (
                    -limit if acceleration < -limit else limit if acceleration > limit else acceleration
                )

    def step(self, dt: float) -> None:
        """``Road.step``: every vehicle's ``step``, then zombies past the end wrap, then the robot's collisions.

        A zombie with ``batched_step``, not crashed, without a pending impact, not recording history,
        on its lane's centre line, parallel to it and not steering is stepped here: the straight case
        of ``ZombieVehicle.step`` (same operations, same order), whose lane tracking keeps the lane.
        """
        vehicles = self.vehicles
        centres = self.lane_centres
        straight = not self.record_history
        xs: list[float] = []
        ys: list[float] = []
        for v in vehicles:
            if straight and getattr(v, "batched_step", False) and not v.crashed and v.impact is None:
                action = v.action
                position = v.position
                x, y = position.tolist()
                if y == centres[v.lane_index[2]] and v.heading == 0.0 and action["steering"] == 0.0:
                    v.timer += dt
                    acceleration = action["acceleration"]
                    speed = v.speed
                    if not v.MIN_SPEED <= speed <= v.MAX_SPEED:
                        acceleration = speed_bounded(v, speed, acceleration)
                    x += speed * dt
                    position[0] = x
                    v.speed = speed + acceleration * dt
                    xs.append(x)
                    ys.append(y)
                    continue
            v.step(dt)
            x, y = v.position.tolist()
            xs.append(x)
            ys.append(y)
        robot = self.robot
        length = self.length
        if xs and max(xs) > length:
            for j, x in enumerate(xs):
                if x > length and vehicles[j] is not robot:
                    self._wrap(vehicles[j])
                    xs[j] = float(vehicles[j].position[0])
        if robot is not None:
            self._robot_collisions(robot, dt, xs, ys)
        self._build_lane_tables(list(zip(xs, ys)))  # the next frame's (collisions move nothing)

    def run_frames(self, frames: int, dt: float) -> None:
        """``frames`` x (``act()``, ``step(dt)``), nothing in between: when every zombie keeps its lane, the
        frames of ``envs.lane_keeping_frames`` (the same bits), the rest (or all) by ``act`` / ``step``."""
        done = 0
        if all(getattr(type(self), name) is getattr(SegmentRoad, name) for name in _FRAMES_USE):
            lists = lane_keeping_frames(self)
            if lists is not None:
                done = lists.run(frames, dt)
        for _ in range(frames - done):
            self.act()
            self.step(dt)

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

    def _collision_reach(self, robot, dt: float) -> tuple[float, float]:
        """(reach, far) of ``_robot_collisions``: the robot's half diagonal plus its frame's travel [m], and
        the |dx| beyond which no vehicle can touch it (dx * dx > r * r for every vehicle)."""
        vehicles = self.vehicles
        if self._diagonals_for != len(vehicles):
            self._max_diagonal = max(float(v.diagonal) for v in vehicles)
            self._diagonals_for = len(vehicles)
        reach = float(robot.diagonal) / 2 + robot.speed * dt
        return reach, 2 * (reach + self._max_diagonal / 2)

    def _robot_collisions(self, robot, dt: float, xs: list[float], ys: list[float], before=None, near=None) -> None:
        """highway-env's ``handle_collisions`` for robot/zombie pairs close enough to touch this frame
        (``xs``, ``ys``: every vehicle's position now), in the order of ``self.vehicles``. Python floats:
        the same IEEE operations as on the numpy scalars, without their overhead. ``before(j)``, if
        given, is called before vehicle j's state is read; ``near``, if given, are indices in increasing
        order of a set of vehicles that holds every one within ``_collision_reach``'s far of the robot
        (those beyond it are not within its reach either: the same answer)."""
        vehicles = self.vehicles
        reach, far = self._collision_reach(robot, dt)
        x, y = robot.position.tolist()
        if near is None:
            near = [j for j, ox in enumerate(xs) if not (ox - x > far or ox - x < -far)]
        beside = False  # not made yet
        for j in near:
            other = vehicles[j]
            if other is robot:
                continue
            r = reach + float(other.diagonal) / 2
            ox, oy = xs[j], ys[j]
            dx = ox - x
            dy = oy - y
            if dx * dx + dy * dy <= r * r:
                if before is not None:
                    before(j)
                if beside is False:
                    beside = _beside_test(robot, x, y, dt)
                if not (beside is not None and beside(other, ox, oy)):
                    robot.handle_collisions(other, dt)


BESIDE_MARGIN_M = 1e-6
"""Lateral clearance [m] beyond which ``_beside_test`` calls a pair apart: far above the rounding of
highway-env's polygon test (about 1e-12 m at these coordinates), far below any real gap."""


def _beside_test(robot, x: float, y: float, dt: float):
    """None, or a test ``(other, other_x, other_y) -> bool``, True when highway-env's
    ``robot._is_colliding(other, dt)`` answers (not intersecting, will not intersect), so that
    ``handle_collisions`` would do nothing: the robot beside a car in the next lane, the common
    close pair in heavy traffic.

    ``utils.are_polygons_intersecting`` tests the robot's edge normals among its axes; on the normal
    n = (-sin h, cos h) of its long edge the robot projects to n.p +/- WIDTH / 2, a car parallel to the
    road (heading 0) to n.q +/- (|sin h| LENGTH + cos h WIDTH) / 2, and the frame's relative motion
    moves them |sin h| x the car's speed x dt closer (the robot's own velocity is along its heading,
    orthogonal to n). If they stay more than ``BESIDE_MARGIN_M`` apart, that axis separates both
    now and after the motion: the test returns (False, False) whatever the other axes give.
    """
    cls = type(robot)
    if not (
        cls.handle_collisions is RoadObject.handle_collisions
        and cls._is_colliding is RoadObject._is_colliding
        and cls.polygon is RoadObject.polygon
        and cls.velocity is Vehicle.velocity
    ):
        return None
    sin_h, cos_h = math.sin(robot.heading), math.cos(robot.heading)
    if cos_h <= 0.0:
        return None
    centre = -sin_h * x + cos_h * y
    half = robot.WIDTH / 2 + BESIDE_MARGIN_M
    drift = abs(sin_h) * dt

    def beside(other, other_x: float, other_y: float) -> bool:
        other_cls = type(other)
        if (
            other.heading != 0.0
            or other_cls.polygon is not RoadObject.polygon
            or other_cls.velocity is not Vehicle.velocity
        ):
            return False
        other_half = (abs(sin_h) * other.LENGTH + cos_h * other.WIDTH) / 2
        gap = abs(-sin_h * other_x + cos_h * other_y - centre) - half - other_half
        return gap - drift * abs(other.speed) > 0.0

    return beside


def track_lane(vehicle) -> None:
    """``Vehicle.on_state_update`` for a straight segment: the lane index from the lateral position
    (no search over every lane of the network), and highway-env's history when it records one."""
    road = vehicle.road
    lane_index = vehicle.lane_index
    y = vehicle.position[1]
    if y != road.lane_centres[lane_index[2]]:  # on its lane's centre line, that lane is the closest
        lane_id = road.lane_id_at(y)
        if lane_id != lane_index[2]:
            vehicle.lane_index = (lane_index[0], lane_index[1], lane_id)
            vehicle.lane = road.lanes[lane_id]
    if road.record_history:
        vehicle.history.appendleft(vehicle.create_from(vehicle))


def speed_bounded(vehicle, speed: float, acceleration: float) -> float:
    """``Vehicle.clip_actions``' speed bounds: no acceleration beyond MAX_SPEED, no braking below MIN_SPEED."""
    if speed > vehicle.MAX_SPEED:
        return min(acceleration, vehicle.MAX_SPEED - speed)
    if speed < vehicle.MIN_SPEED:
        return max(acceleration, vehicle.MIN_SPEED - speed)
    return acceleration
