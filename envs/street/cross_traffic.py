"""Vehicles on the cross streets of ``pharos-street-v1``'s junctions (a two-lane cross street each).

The street's physics is 1-D along x (``SegmentRoad``), the junctions are straight pieces of it, so a
cross lane is a line across the street at x = the junction's middle +- half a lane width, in the same
frame: a cross vehicle is a highway-env vehicle there with heading +-pi/2, and the robot meets it
through highway-env's own collision test (``robot.handle_collisions``), not by a rule.

Each cross vehicle is an IDM driver with the street zombies' model and constants
(``ZombieVehicle``): it follows its leader in its lane and, at a signal, stops for its red and for a
yellow it can stop for at 5 m/s^2 (as ``StreetZombie``), against a standing obstacle at its stop line
``CROSS_STOP_M`` from the street's centre line. Its light is the complement of ours with all-red
clearances: our red is [all-red, cross green, cross yellow (our yellow_s), all-red]. At a stop sign
the cross street is the major road (a two-way stop): its vehicles do not stop.

Arrivals are Poisson at ``cross_traffic.flow_vph`` per lane, at the lane's entry ``CROSS_REACH_M``
from the centre line (they leave ``CROSS_LEAVE_M`` past it); an arrival waits while the entry is
occupied (a queue beyond the view), at most ``MAX_PENDING``. Only junctions near the robot are
simulated (``ACTIVE_AHEAD_FT`` ahead to ``ACTIVE_BEHIND_FT`` behind); a junction starts ``WARMUP_S``
of simulated time before it comes into range, so its queues and gaps are as if it had always run.
Each junction draws from its own generator, spawned from one SeedSequence per lap, so its traffic
does not depend on when it comes into range.
"""

from __future__ import annotations

import math

import numpy as np
from highway_env.vehicle.behavior import IDMVehicle

from envs.street.road import CROSS_STREET_M, LANE_WIDTH_M, StopLine, Street
from envs.street.rules import STOP_DECELERATION_M_S2
from envs.units import FT_PER_M, ft_to_m
from envs.zombie_vehicle import ZombieVehicle

CROSS_REACH_M = 120.0
"""A cross lane starts this far from the street's centre line: a car entering at 44 ft/s needs 8.7 s to
reach the street, more than a stopped robot needs to cross (3.6 s) plus the gap margin."""
CROSS_STOP_M = LANE_WIDTH_M / 2 + 4.0
"""A cross vehicle's front stops this far from the street's centre line (the lane's edge plus 4 m)."""
ZONE_HALF_M = LANE_WIDTH_M / 2 + IDMVehicle.WIDTH / 2
"""A cross vehicle is in the street's lane while its front is past -ZONE_HALF_M and its rear not past +ZONE_HALF_M."""
GO_ACCELERATION_FTPS2 = 10.0
"""The acceleration a gap is judged for (envs.ACCELERATIONS_FTPS2's second-hardest)."""
ACTIVE_AHEAD_FT = 400.0
"""A junction runs from when the robot's front is this near (9 s at the 44 ft/s limit; before it its
warm-up gives the state it would have had) ..."""
ACTIVE_BEHIND_FT = 40.0
"""... until its front is this far past the junction's end (its rear, 16.4 ft behind, is then clear)."""
CROSS_LEAVE_M = CROSS_STREET_M
"""A cross vehicle leaves when its rear is this far past the street's centre line (the drawn cross street's end)."""
WARMUP_S = CROSS_REACH_M / ft_to_m(30.0)
"""A junction is simulated this long (13 s) before it comes into range: the slowest cross car then has
come from the lane's entry to the street, so every car that can reach the street soon is there with
the queue the lights gave it (the lane past the street fills before the robot, 400 ft away, arrives)."""
MAX_PENDING = 5


def cross_light(line: StopLine, all_red_s: float, time_s: float) -> str:
    """The cross street's light at lap time ``time_s`` (any sign): red during our green and yellow, then
    all-red, green, yellow, all-red within our red."""
    cycle = line.green_s + line.yellow_s + line.red_s
    state, since = line.light(time_s % cycle)
    if state != "red" or since < all_red_s:
        return "red"
    if since < line.red_s - all_red_s - line.yellow_s:
        return "green"
    if since < line.red_s - all_red_s:
        return "yellow"
    return "red"


class CrossVehicle(ZombieVehicle):
    """An IDM car on a cross lane; ``s`` is its centre's progress from the lane's entry (m)."""

    def __init__(self, road, lane: CrossLane, speed: float, target_speed: float) -> None:
        super().__init__(None, np.array([lane.x_m, -lane.sign * CROSS_REACH_M]), lane.sign * math.pi / 2, speed)
        self.road = road
        self.target_speed = float(target_speed)
        self.s = 0.0

    def advance(self, acceleration: float, dt: float, sign: int) -> None:
        """Euler step along the lane (speed held >= 0); an impact from a collision moves and crashes it."""
        if self.crashed:
            acceleration = -self.speed / dt
        self.s += self.speed * dt
        self.speed = max(self.speed + acceleration * dt, 0.0)
        self.position[1] = sign * (self.s - CROSS_REACH_M)
        if self.impact is not None:
            self.position += self.impact
            self.crashed = True
            self.impact = None


IDM = IDMVehicle
_A_MAX = IDM.COMFORT_ACC_MAX
_TWO_SQRT_AB = 2 * math.sqrt(-IDM.COMFORT_ACC_MAX * IDM.COMFORT_ACC_MIN)
_HALF_LENGTH = IDM.LENGTH / 2


def idm_accelerations(vehicles: list[CrossVehicle], stop_s: float | None) -> list[float]:
    """IDM for a lane's vehicles, leader first: ``ZombieVehicle.acceleration`` + ``desired_gap`` (the same
    terms and constants; parallel vehicles, so dv = v - v_front), and against a standing car half a
    length past ``stop_s`` for each that can stop there at 5 m/s^2 (None: no stop)."""
    out = []
    front_s = front_speed = None
    s0, headway, delta, limit = IDM.DISTANCE_WANTED, IDM.TIME_WANTED, IDM.DELTA, IDM.ACC_MAX
    for v in vehicles:
        speed, s = v.speed, v.s
        free = _A_MAX * (1.0 - (speed / v.target_speed) ** delta)
        acceleration = free
        if front_s is not None:
            d = max(front_s - s, 1e-2)
            gap = s0 + speed * headway + speed * (speed - front_speed) / _TWO_SQRT_AB
            acceleration -= _A_MAX * (gap / d) ** 2
        if stop_s is not None and stop_s - s - _HALF_LENGTH >= speed * speed / (2 * STOP_DECELERATION_M_S2):
            d = max(stop_s + _HALF_LENGTH - s, 1e-2)
            gap = s0 + speed * headway + speed * speed / _TWO_SQRT_AB
            acceleration = min(acceleration, free - _A_MAX * (gap / d) ** 2)
        out.append(-limit if acceleration < -limit else limit if acceleration > limit else acceleration)
        front_s, front_speed = s, speed
    return out


class CrossLane:
    """One cross lane of a junction: its vehicles (leader first), its arrivals, its light."""

    def __init__(self, line: StopLine, sign: int, rng: np.random.Generator, settings, all_red_s: float) -> None:
        middle_m = ft_to_m((line.line_ft + line.end_ft) / 2)
        self.line = line
        self.sign = sign
        self.x_m = middle_m + sign * LANE_WIDTH_M / 2
        self.rng = rng
        self.rate_per_s = float(settings.flow_vph) / 3600.0
        self.speeds_mps = [ft_to_m(v) for v in settings.desired_speed_ftps]
        self.all_red_s = float(all_red_s)
        self.vehicles: list[CrossVehicle] = []
        self.pending = 0
        self.next_arrival_s = math.inf
        self.stop_s = CROSS_REACH_M - CROSS_STOP_M  # where a stopping car's front stops

    def start(self, time_s: float) -> None:
        if self.rate_per_s > 0:
            self.next_arrival_s = time_s + float(self.rng.exponential(1.0 / self.rate_per_s))

    def frame(self, road, time_s: float, dt: float, stopping: bool) -> None:
        """Arrivals up to ``time_s``, then every vehicle's IDM and step; vehicles past the far end leave.
        ``stopping``: the cross light is not green (a signal's)."""
        if self.idle(time_s):
            return
        while self.next_arrival_s <= time_s:
            self.pending = min(self.pending + 1, MAX_PENDING)
            self.next_arrival_s += float(self.rng.exponential(1.0 / self.rate_per_s))
        if self.pending and self._entry_clear():
            low, high = self.speeds_mps
            target = low if low == high else float(self.rng.uniform(low, high))
            self.vehicles.append(CrossVehicle(road, self, target, target))
            self.pending -= 1
        accelerations = idm_accelerations(self.vehicles, self.stop_s if stopping else None)
        for v, a in zip(self.vehicles, accelerations):
            v.advance(a, dt, self.sign)
        if self.vehicles and self.vehicles[0].s - IDMVehicle.LENGTH / 2 > CROSS_REACH_M + CROSS_LEAVE_M:
            self.vehicles.pop(0)

    def idle(self, time_s: float) -> bool:
        """No vehicle on the lane and none arriving by ``time_s``: the frame changes nothing."""
        return not self.vehicles and not self.pending and self.next_arrival_s > time_s

    def _entry_clear(self) -> bool:
        if not self.vehicles:
            return True
        last = self.vehicles[-1]
        speed = max(self.speeds_mps)
        return last.s - last.LENGTH >= IDMVehicle.DISTANCE_WANTED + speed * IDMVehicle.TIME_WANTED

    def first_conflict_s(self, speed_floor_mps: float = 0.1) -> float:
        """Seconds until the next car of this lane enters the street's lane (0: one is in it; inf: none)."""
        entry = CROSS_REACH_M - ZONE_HALF_M
        leave = CROSS_REACH_M + ZONE_HALF_M
        soonest = math.inf
        for v in self.vehicles:
            half = v.LENGTH / 2
            if v.s - half > leave:
                continue
            if v.s + half >= entry:
                return 0.0
            soonest = min(soonest, (entry - v.s - half) / max(v.speed, speed_floor_mps))
        return soonest


def _frame(lanes: list[CrossLane], road, time_s: float, dt: float) -> None:
    """One frame of a junction's lanes (its cross light once for both)."""
    if all(lane.idle(time_s) for lane in lanes):
        return
    line = lanes[0].line
    stopping = line.kind == "signal" and cross_light(line, lanes[0].all_red_s, time_s) != "green"
    for lane in lanes:
        lane.frame(road, time_s, dt, stopping)


class CrossTraffic:
    """The cross lanes of every junction with cross vehicles; only those near the robot are simulated."""

    def __init__(self, street: Street, settings, seed: int, all_red_s: dict[int, float], enabled: bool = True) -> None:
        cross = settings.cross_traffic
        self.settings = cross
        self.junctions = [
            line
            for line in street.stop_lines
            if enabled
            and cross.flow_vph > 0
            and ((line.kind == "signal" and line.cross_traffic) or (line.kind == "stop_sign" and cross.at_stop_signs))
        ]
        self.all_red_s = all_red_s
        seeds = np.random.SeedSequence(seed).spawn(max(len(self.junctions), 1))
        self._seeds = dict(zip((line.index for line in self.junctions), seeds))
        self.active: dict[int, list[CrossLane]] = {}
        self._done: set[int] = set()
        self.margin_s = float(cross.gap_margin_s)

    def lanes_at(self, line: StopLine) -> list[CrossLane]:
        return self.active.get(line.index, [])

    def count(self) -> int:
        """Cross vehicles simulated now."""
        return sum(len(lane.vehicles) for lanes in self.active.values() for lane in lanes)

    def vehicles(self):
        for lanes in self.active.values():
            for lane in lanes:
                yield from lane.vehicles

    def frame(self, road, dt: float) -> None:
        """One physics frame (after the street's vehicles moved): activation, every lane, the robot's collisions."""
        self.update_active(road, dt)
        time_s = road.time_s
        for lanes in self.active.values():
            _frame(lanes, road, time_s, dt)
        self._collisions(road.robot, dt)

    def update_active(self, road, dt: float) -> None:
        """Start the junctions the robot has come near (after their warm-up), drop those it has left."""
        robot = road.robot
        front_ft = float(robot.position[0]) * FT_PER_M + robot.LENGTH / 2 * FT_PER_M
        time_s = road.time_s
        for line in self.junctions:
            if line.index in self._done:
                continue
            near = line.line_ft - ACTIVE_AHEAD_FT <= front_ft <= line.end_ft + ACTIVE_BEHIND_FT
            if near and line.index not in self.active:
                self._activate(road, line, time_s, dt)
            elif not near and line.index in self.active:
                del self.active[line.index]
                self._done.add(line.index)

    def _activate(self, road, line: StopLine, time_s: float, dt: float) -> None:
        rng = np.random.default_rng(self._seeds[line.index])
        lanes = [CrossLane(line, sign, rng, self.settings, self.all_red_s.get(line.index, 0.0)) for sign in (-1, 1)]
        frames = round(WARMUP_S / dt)
        start = time_s - frames * dt
        for lane in lanes:
            lane.start(start)
        for k in range(1, frames + 1):
            _frame(lanes, road, start + k * dt, dt)
        self.active[line.index] = lanes

    def _collisions(self, robot, dt: float) -> None:
        """highway-env's collision test of the robot with the cross vehicles that could touch it this frame."""
        x, y = float(robot.position[0]), float(robot.position[1])
        reach = robot.LENGTH + robot.speed * dt + IDMVehicle.LENGTH
        for lanes in self.active.values():
            if abs(lanes[0].x_m - x) >= reach + LANE_WIDTH_M:
                continue
            for lane in lanes:
                for v in lane.vehicles:
                    if abs(float(v.position[0]) - x) < reach and abs(float(v.position[1]) - y) < reach:
                        robot.handle_collisions(v, dt)

    def gap_enough(self, line: StopLine, front_ft: float, speed_ftps: float, length_ft: float) -> bool:
        """True when a car with its front at ``front_ft`` driving ``speed_ftps``, accelerating at 10 ft/s^2,
        clears each cross lane (its rear past the lane's far edge) more than ``gap_margin_s`` before that
        lane's next car reaches the street's lane; False while one is in it."""
        a = GO_ACCELERATION_FTPS2
        v = max(float(speed_ftps), 0.0)
        rear_ft = front_ft - length_ft
        for lane in self.lanes_at(line):
            clear_ft = (lane.x_m + IDMVehicle.WIDTH / 2) * FT_PER_M - rear_ft
            clear_s = (-v + math.sqrt(v * v + 2 * a * max(clear_ft, 0.0))) / a
            if lane.first_conflict_s() <= clear_s + self.margin_s:
                return False
        return True
