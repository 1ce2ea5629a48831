"""``pharos-street-v1``: the street with cross vehicles, legal holding, the early violation term, more percepts."""

from __future__ import annotations

from envs.command_action import RobotCommandAction
from envs.command_filter import FilterResult
from envs.street.config_v1 import HARD_BRAKING_FTPS2, StreetV1Config, ite_all_red_s
from envs.street.cross_traffic import CrossTraffic
from envs.street.road import Street, StreetRoad
from envs.street.rules import RobotRules, StreetZombie
from envs.street.task import STREET_TERMS, PharosStreetEnv, StreetPercepts
from envs.units import FT_PER_M

STREET_V1_TERMS = (*STREET_TERMS, "violation_committed")
"""``info["rewards"]`` terms of v1: v0's, plus violations on the decision they became unavoidable."""


class HoldingCommandAction(RobotCommandAction):
    """v1's commands: braking at 0 ft/s is not filtered (the robot holds at 0: its speed never goes below)."""

    def check(self, acceleration_ftps2: float, lane_change: str) -> FilterResult:
        robot = self.controlled_vehicle
        if acceleration_ftps2 < 0.0 and robot.speed * FT_PER_M <= 0.0:
            return FilterResult(acceleration_ftps2, lane_change)
        return super().check(acceleration_ftps2, lane_change)


class RobotRulesV1(RobotRules):
    """v0's rules without the rule-made crash on red: cross vehicles collide for real."""

    def _crossed(self, robot, line, time_s: float) -> None:
        if line.kind == "signal":
            if line.light(time_s)[0] == "red":
                self._violation("red_light", line)
        elif line.index not in self.stopped_at:
            self._violation("stop_sign", line)


class StreetZombieV1(StreetZombie):
    """A street zombie that, after its stop at a stop sign, waits for a cross gap (as the robot must)."""

    def _must_stop(self, line, front_ft: float, road) -> bool:
        if super()._must_stop(line, front_ft, road):
            return True
        if line.kind != "stop_sign" or road.cross is None:
            return False
        return not road.cross.gap_enough(line, front_ft, self.speed * FT_PER_M, self.LENGTH * FT_PER_M)


class StreetV1Percepts(StreetPercepts):
    """v0's street percepts plus ``stopping_margin_ft``, ``light_time_left_s``, ``distance_to_speed_sign``,
    ``next_speed_limit`` and ``cross_gap_enough`` (envs.street.config_v1.V1_PERCEPT_DESCRIPTIONS), and the
    opt-in ``stopped_at_sign`` (V1_OPT_IN_PERCEPT_DESCRIPTIONS)."""

    def __init__(self, env, names, sensor_range_ft, top_speed_ftps, lanes_count) -> None:
        super().__init__(env, names, sensor_range_ft, top_speed_ftps, lanes_count)
        r = float(sensor_range_ft)
        bounds = {
            "stopping_margin_ft": (-(top_speed_ftps**2) / (2 * HARD_BRAKING_FTPS2), r),
            "light_time_left_s": (0.0, 60.0),
            "distance_to_speed_sign": (0.0, r),
            "next_speed_limit": (0.0, top_speed_ftps),
            "cross_gap_enough": (0.0, 2.0),
            "stopped_at_sign": (0.0, 4.0),
        }
        for i, name in enumerate(self.names):
            if name in bounds:
                self.low[i], self.high[i] = bounds[name]
        self._stopped_at_sign = "stopped_at_sign" in self.names  # opt-in: no junction test on a step without it

    def values(self) -> dict[str, float]:
        values = super().values()
        robot = self.env.vehicle
        road = robot.road
        street: Street = road.street
        r = self.sensor_range_ft
        x = float(robot.position[0]) * FT_PER_M
        front = x + robot.LENGTH / 2 * FT_PER_M
        speed = float(robot.speed) * FT_PER_M
        line = street.next_stop_line(front)
        in_range = line is not None and line.line_ft - front <= r
        margin = line.line_ft - front - speed * speed / (2 * HARD_BRAKING_FTPS2) if in_range else r
        values["stopping_margin_ft"] = margin
        values["light_time_left_s"] = 0.0
        values["cross_gap_enough"] = 0.0
        values["stopped_at_sign"] = 0.0
        if self._stopped_at_sign:
            values["stopped_at_sign"] = _stop_sign_junction(road, front, speed, robot.LENGTH * FT_PER_M)
        if in_range and line.kind == "signal":
            state, since = line.light(road.time_s)
            if state == "yellow":
                values["light_time_left_s"] = line.yellow_s - since
        elif in_range:
            enough = road.cross.gap_enough(line, front, speed, robot.LENGTH * FT_PER_M)
            values["cross_gap_enough"] = 2.0 if enough else 1.0
            if values["stopped_at_sign"] == 0.0:  # inside a stop sign's junction, the junction comes first
                values["stopped_at_sign"] = 2.0 if line.index in road.rules.stopped_at else 1.0
        sign = next(((at, limit) for at, limit in street.speed_signs_ft if at > x), None)
        sign_in_range = sign is not None and sign[0] - front <= r
        values["distance_to_speed_sign"] = max(sign[0] - front, 0.0) if sign_in_range else r
        values["next_speed_limit"] = sign[1] if sign_in_range else street.limit_at(x)
        return values


def _stop_sign_junction(road, front_ft: float, speed_ftps: float, length_ft: float) -> float:
    """``stopped_at_sign`` inside a stop sign's junction (whatever is ahead): 3 if the cross gap lets the
    robot clear it, 4 if not; else 0 (then the stop sign ahead, if any, sets it)."""
    line = road.street.previous_stop_line(front_ft)
    if line is None or line.kind != "stop_sign" or front_ft - length_ft >= line.end_ft:
        return 0.0
    if road.cross is None or road.cross.gap_enough(line, front_ft, speed_ftps, length_ft):
        return 3.0
    return 4.0


class PharosStreetV1Env(PharosStreetEnv):
    """
    ``pharos-street-v0``'s street with real cross traffic, legal holding and percepts of danger ahead.

    ## Description
    As ``pharos-street-v0`` (envs/street/task.py), with, at every signal with ``cross_traffic`` and
    every stop sign (``cross_traffic.at_stop_signs``), vehicles on a two-lane cross street
    (envs/street/cross_traffic.py): IDM drivers as the zombies, arriving at ``cross_traffic.flow_vph``
    per lane, crossing on their green and queueing on their red; the signal's red holds an all-red
    ``cross_traffic.all_red_s`` (default ITE's (W + 20 ft) / v: 1.36 s) on both sides of the cross
    green and yellow. A stop sign is a two-way stop: the cross street does not stop; the robot must
    stop in the zone, then go into a gap. A collision with a cross vehicle is highway-env's vehicle
    collision (terminated, ``collision`` term); entering on red is a violation whether or not a car
    is there. Zombies at a stop sign wait for a gap too. Presets (``road.preset``,
    envs.street.config_v1.STREET_V1_PRESETS): ``intersection_no_traffic``, ``intersections``,
    ``closely_spaced``, ``bends``, ``mixed`` (the default).

    ## Action Space
    ``Discrete(7)`` as v0; braking at 0 ft/s holds the car at 0 (``hold_at_standstill``: not filtered,
    no penalty).

    ## Observation Space
    v0's percepts plus (``percepts: null``): ``closing_speed`` always; ``stopping_margin_ft`` with stop
    lines; ``light_time_left_s`` with signals; ``distance_to_speed_sign``, ``next_speed_limit`` with
    speed signs; ``cross_gap_enough`` (0 none, 1 no, 2 yes) with stop signs. Opt-in (a ``percepts:``
    list): ``stopped_at_sign`` (0 none, 1 not yet stopped in the zone, 2 stopped, 3/4 in its junction with
    / without the cross gap to clear it) with stop signs.

    ## Rewards
    v0's terms, with ``violation`` (crossings, weight ``violation_reward``, 0 on v1) and
    ``violation_committed``: violations on the decision after which they became unavoidable (a red, or a
    yellow that is red on arrival at the current speed, with the line nearer than v^2 / 40 ft + one
    decision's travel v x 0.5 s; a stop sign at its crossing), weight ``violation_committed_reward`` (-5).

    ## Information
    v0's keys plus ``violations_committed`` (this lap), ``light_state`` of the next stop line in
    sensor range ("none", "green", "yellow", "red", "stop_sign"), ``distance_to_stop_line_ft`` (the
    sensor range when none) and ``cross_vehicles`` (simulated now).

    ## Version History
    - v1: cross vehicles, all-red, stop signs with right of way, legal holding, the early violation term,
      the v1 percepts and presets.
    """

    config_model = StreetV1Config
    settings: StreetV1Config
    zombie_class = StreetZombieV1
    percept_observation = StreetV1Percepts

    def define_spaces(self) -> None:
        super().define_spaces()
        s = self.settings
        if s.hold_at_standstill:
            self.action_type = HoldingCommandAction(self, self.LATERAL, s.longitudinal_filter_reward, 0.0)

    rules_class = RobotRulesV1

    def _make_road(self) -> StreetRoad:
        s = self.settings
        road = super()._make_road()
        all_red = {line.index: self._all_red_s(line) for line in self.street.stop_lines if line.kind == "signal"}
        self.all_red_s = all_red
        seed = int(self.np_random.integers(2**63)) if s.other_vehicles() else 0
        road.cross = CrossTraffic(self.street, s, seed, all_red, enabled=s.other_vehicles())
        return road

    def _all_red_s(self, line) -> float:
        configured = self.settings.cross_traffic.all_red_s
        if configured is not None:
            return float(configured)
        return ite_all_red_s(line.end_ft - line.line_ft, self.street.limit_at(line.line_ft))

    def _add_zombies(self, road) -> None:
        if self.settings.other_vehicles():
            super()._add_zombies(road)
        else:
            self.lap_traffic = None

    def _reset(self) -> None:
        super()._reset()
        self.road.cross.update_active(self.road, self._frame_dt_s)  # the junctions in range, warmed up
        self._last_terms["violation_committed"] = 0.0
        self._charged: set[int] = set()
        self._crossings_seen = 0
        self.violations_committed = 0

    def _task_terms(self) -> dict[str, float]:
        terms = super()._task_terms()
        terms["violation_committed"] = float(self._newly_committed())
        return terms

    def _task_weights(self) -> dict[str, float]:
        weights = super()._task_weights()
        weights["violation_committed"] = float(self.settings.violation_committed_reward)
        return weights

    def _newly_committed(self) -> int:
        """Violations charged this decision: a crossing not charged before, or a red now unavoidable."""
        rules = self.road.rules
        count = 0
        for event in rules.events[self._crossings_seen :]:
            if event["kind"] != "left_road" and event["segment"] not in self._charged:
                self._charged.add(event["segment"])
                count += 1
        self._crossings_seen = len(rules.events)
        line = self._unavoidable_red()
        if line is not None:
            self._charged.add(line.index)
            count += 1
        self.violations_committed += count
        return count

    def _unavoidable_red(self):
        robot = self.vehicle
        front = float(robot.position[0]) * FT_PER_M + robot.LENGTH / 2 * FT_PER_M
        line = self.street.next_stop_line(front)
        if line is None or line.kind != "signal" or line.index in self._charged:
            return None
        speed = float(robot.speed) * FT_PER_M
        distance = line.line_ft - front
        if distance >= speed * speed / (2 * HARD_BRAKING_FTPS2) + speed * self._decision_interval_s:
            return None
        state, since = line.light(self.road.time_s)
        if state == "red" or (state == "yellow" and line.yellow_s - since < distance / max(speed, 1e-9)):
            return line
        return None

    def _info(self, obs, action=None) -> dict:
        info = super()._info(obs, action)
        robot = self.vehicle
        front = float(robot.position[0]) * FT_PER_M + robot.LENGTH / 2 * FT_PER_M
        r = float(self.settings.sensor_range_ft)
        line = self.street.next_stop_line(front)
        in_range = line is not None and line.line_ft - front <= r
        state = "none"
        if in_range:
            state = line.light(self.road.time_s)[0] if line.kind == "signal" else "stop_sign"
        info["light_state"] = state
        info["distance_to_stop_line_ft"] = float(line.line_ft - front) if in_range else r
        info["violations_committed"] = int(getattr(self, "violations_committed", 0))
        info["cross_vehicles"] = self.road.cross.count()
        return info

    def render(self):
        if self.render_mode is not None and self.viewer is None:
            from envs.street.render import StreetViewer

            self.viewer = StreetViewer(self)
        return super().render()
