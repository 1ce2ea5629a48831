"""The street's rules: what the robot did wrong this frame, and zombies that obey the rules.

Robot (``RobotRules``, checked after every physics frame, the front bumper against each stop line):
- its front crosses a signal's stop line while the light is red: a violation (entering on yellow is
  legal: the permissive yellow rule of the Uniform Vehicle Code, section 11-202); with cross traffic
  the junction is occupied on our red, so that is also a collision;
- its front crosses a stop sign's line without having been below ``stop_speed_ftps`` with the front
  within ``stop_zone_ft`` before the line: a violation;
- its centre is in a bend above the advisory speed + ``bend_speed_margin_ftps``: those seconds are the
  ``bend_speed`` term; above the skid speed it leaves the road (crashed, terminated).

Zombies (``StreetZombie``): highway-env's IDM against the leader, and also against a standing
obstacle at a stop line they must stop for: a red or yellow light they can stop for at
``STOP_DECELERATION_M_S2`` (else they go on, as a driver in the dilemma zone does), or a stop sign
until they have stopped in its zone. Their desired speed is capped by the street's limits and bend
advisories ahead (``Street.safe_speed_ftps``), so they slow for bends and queue at lights.
"""

from __future__ import annotations

import numpy as np

from envs.street.road import StopLine, Street
from envs.units import FT_PER_M, ft_to_m
from envs.zombie_vehicle import ZombieVehicle

STOP_DECELERATION_M_S2 = 5.0
"""A zombie stops for a red or yellow light if it can at this deceleration (highway-env's
IDMVehicle.COMFORT_ACC_MIN, -5 m/s^2 = 16.4 ft/s^2), else it drives on."""

ANTICIPATION_DECELERATION_FTPS2 = 10.0
"""Zombies (and the expert) slow for a bend or a lower limit ahead at 10 ft/s^2, about AASHTO's
comfortable deceleration of 11.2 ft/s^2 (Green Book section 3.2.2)."""

LOOKAHEAD_FT = 500.0
"""How far ahead zombies look for bends, limits and stop lines."""


class RobotRules:
    """Per-lap record of the robot's violations, bend-speed seconds and stops at stop signs."""

    def __init__(self, street: Street, settings) -> None:
        self.street = street
        self.stop_speed_ftps = float(settings.stop_speed_ftps)
        self.stop_zone_ft = float(settings.stop_zone_ft)
        self.margin_ftps = float(settings.bend_speed_margin_ftps)
        self.violations = 0
        self.events: list[dict] = []
        self.bend_speed_s = 0.0
        self.left_road = False
        self.stopped_at: set[int] = set()
        self._front_ft: float | None = None

    def start_decision(self) -> None:
        self.bend_speed_s = 0.0

    def after_frame(self, road, dt: float) -> None:
        robot = road.robot
        x_ft = float(robot.position[0]) * FT_PER_M
        front = x_ft + robot.LENGTH / 2 * FT_PER_M
        speed = float(robot.speed) * FT_PER_M
        previous = front if self._front_ft is None else self._front_ft
        self._front_ft = front
        for line in self.street.stop_lines_from(min(front, previous)):  # those behind both can match neither test
            if line.line_ft > front + self.stop_zone_ft:
                break
            if speed < self.stop_speed_ftps and line.line_ft - self.stop_zone_ft <= front <= line.line_ft:
                self.stopped_at.add(line.index)
            if previous < line.line_ft <= front:
                self._crossed(robot, line, road.time_s)
        bend = self.street.bend_at_or_ahead(x_ft)
        if bend is not None and bend.start_ft <= x_ft:
            if speed > bend.advisory_ftps + self.margin_ftps:
                self.bend_speed_s += dt
            if speed > bend.skid_ftps and not robot.crashed:
                robot.crashed = True
                self.left_road = True
                self.events.append({"kind": "left_road", "segment": bend.index, "speed_ftps": speed})

    def _crossed(self, robot, line: StopLine, time_s: float) -> None:
        if line.kind == "signal":
            state, _ = line.light(time_s)
            if state == "red":
                self._violation("red_light", line)
                if line.cross_traffic:
                    robot.crashed = True
        elif line.index not in self.stopped_at:
            self._violation("stop_sign", line)

    def _violation(self, kind: str, line: StopLine) -> None:
        self.violations += 1
        self.events.append({"kind": kind, "segment": line.index, "line_ft": line.line_ft})


class _StandingObstacle:
    """What IDM sees at a stop line: a vehicle standing still, placed so the front bumper stops at
    about IDM's jam distance before the line."""

    __slots__ = ("heading", "position", "speed")

    def __init__(self) -> None:
        self.position = np.zeros(2)
        self.speed = 0.0
        self.heading = 0.0


class StreetZombie(ZombieVehicle):
    """A zombie that stops for red/yellow lights it can stop for and at stop signs, and slows for
    bends and lower limits ahead."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.desired_speed = self.target_speed
        self._cleared_stop_sign: int | None = None
        self._obstacle = _StandingObstacle()

    def act(self, action=None) -> None:
        if self.crashed:
            return
        road = self.road
        street: Street = road.street
        x_ft = float(self.position[0]) * FT_PER_M
        front_ft = x_ft + self.LENGTH / 2 * FT_PER_M
        safe = street.safe_speed_ftps(x_ft, ANTICIPATION_DECELERATION_FTPS2, LOOKAHEAD_FT)
        self.target_speed = min(self.desired_speed, ft_to_m(safe))
        super().act()
        line = street.next_stop_line(front_ft)
        if line is None or line.index != self._cleared_stop_sign:
            self._cleared_stop_sign = None
        if line is not None and line.line_ft - front_ft <= LOOKAHEAD_FT and self._must_stop(line, front_ft, road):
            self._obstacle.position[0] = ft_to_m(line.line_ft) + self.LENGTH / 2
            a = self.acceleration(self, self._obstacle)
            self.action["acceleration"] = max(min(self.action["acceleration"], a), -self.ACC_MAX)

    def _must_stop(self, line: StopLine, front_ft: float, road) -> bool:
        distance_m = ft_to_m(line.line_ft - front_ft)
        if line.kind == "stop_sign":
            if self._cleared_stop_sign == line.index:
                return False
            if self.speed * FT_PER_M < road.rules.stop_speed_ftps and distance_m * FT_PER_M <= road.rules.stop_zone_ft:
                self._cleared_stop_sign = line.index
                return False
            return True
        state, _ = line.light(road.time_s)
        if state == "green":
            return False
        return distance_m >= self.speed**2 / (2 * STOP_DECELERATION_M_S2)
