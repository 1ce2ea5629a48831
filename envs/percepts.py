"""Named percepts: the observation vector the robot's controller asks Pharos/R for (paper section 3).

All values in feet and seconds. Gaps are bumper to bumper along the road; the sensor sees
``sensor_range_ft`` ahead and behind: a gap larger than that, or no car at all, reads as the
sensor range. A gap into an adjacent lane that does not exist reads 0 ("blocked"), and so does a
car alongside. Every value is clipped to its ``Box`` bounds.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from highway_env.envs.common.observation import ObservationType
from highway_env.vehicle.kinematics import Vehicle

from envs.units import FT_PER_M
from icarus_common.errors import ConfigError, short_repr

MAX_SPEED_FTPS = Vehicle.MAX_SPEED * FT_PER_M
"""highway-env's Vehicle.MAX_SPEED (40 m/s, about 131 ft/s): no vehicle drives faster."""

PERCEPT_DESCRIPTIONS = {
    "speed": "robot speed (ft/s)",
    "gap_ahead": "gap to the next car ahead in the robot's lane (ft)",
    "closing_speed": "robot speed minus the speed of that car (ft/s); 0 with no car in range",
    "lane_index": "robot's lane, 0 = leftmost",
    "gap_ahead_left": "gap to the next car ahead in the lane to the left (ft); 0 = no such lane",
    "gap_behind_left": "gap to the next car behind in the lane to the left (ft); 0 = no such lane",
    "gap_ahead_right": "gap to the next car ahead in the lane to the right (ft); 0 = no such lane",
    "gap_behind_right": "gap to the next car behind in the lane to the right (ft); 0 = no such lane",
    "lane_change_active": "1 while a lane change is under way, else 0",
}
SIDE_CLOSING_PERCEPT_DESCRIPTIONS = {
    "closing_speed_left": "robot speed minus the speed of the next car ahead in the lane to the left (ft/s); "
    "0 with no such car in range or no such lane",
    "closing_speed_right": "robot speed minus the speed of the next car ahead in the lane to the right (ft/s); "
    "0 with no such car in range or no such lane",
}
"""Opt-in multi-lane percepts (name them in ``percepts``): no released id's default lists them."""
SINGLE_LANE_PERCEPTS = ("speed", "gap_ahead", "closing_speed")
MULTILANE_PERCEPTS = (*PERCEPT_DESCRIPTIONS, *SIDE_CLOSING_PERCEPT_DESCRIPTIONS)
REQUIRED_PERCEPTS = ("speed", "gap_ahead")
"""The paper's two percepts, always first."""


def check_percept_names(names: object, allowed: tuple[str, ...]) -> None:
    """ValueError naming config key 'percepts' unless ``names`` is a valid percept selection."""
    names = list(names)
    if names[:2] != list(REQUIRED_PERCEPTS):
        raise ConfigError(f"must start with 'speed', 'gap_ahead', got {short_repr(names)}", key="percepts")
    for name in names:
        if name not in allowed:
            hint = "" if name not in MULTILANE_PERCEPTS else " (multi-lane only)"
            raise ConfigError(
                f"has an unknown percept {short_repr(name, 80)}{hint}; choose from {list(allowed)}", key="percepts"
            )
    if len(set(names)) != len(names):
        raise ConfigError(f"lists a percept twice: {short_repr(names)}", key="percepts")


class PerceptObservation(ObservationType):
    """highway-env observation type producing the float32 vector of the configured percepts."""

    def __init__(
        self, env, names: tuple[str, ...], sensor_range_ft: float, top_speed_ftps: float, lanes_count: int
    ) -> None:
        super().__init__(env)
        self.names = tuple(names)
        self.sensor_range_ft = float(sensor_range_ft)
        bounds = {
            "speed": (0.0, top_speed_ftps),
            "gap_ahead": (0.0, sensor_range_ft),
            "closing_speed": (-MAX_SPEED_FTPS, MAX_SPEED_FTPS),
            "lane_index": (0.0, float(lanes_count - 1)),
            "lane_change_active": (0.0, 1.0),
        }
        for side in ("left", "right"):
            bounds[f"gap_ahead_{side}"] = bounds[f"gap_behind_{side}"] = (0.0, sensor_range_ft)
            bounds[f"closing_speed_{side}"] = bounds["closing_speed"]
        self.low = np.array([bounds[n][0] for n in self.names], dtype=np.float32)
        self.high = np.array([bounds[n][1] for n in self.names], dtype=np.float32)

    def space(self) -> spaces.Box:
        return spaces.Box(low=self.low, high=self.high, dtype=np.float32)

    def observe(self) -> np.ndarray:
        values = self.values()
        return np.clip(np.array([values[n] for n in self.names], dtype=np.float32), self.low, self.high)

    def _gap(self, robot, other, ahead: bool) -> float:
        if other is None:
            return self.sensor_range_ft
        centre_distance = other.position[0] - robot.position[0]
        if not ahead:
            centre_distance = -centre_distance
        gap = (centre_distance - (other.LENGTH + robot.LENGTH) / 2) * FT_PER_M
        return min(max(gap, 0.0), self.sensor_range_ft)

    def values(self) -> dict[str, float]:
        """Every requested percept as a plain float (only the ones in ``names`` are computed)."""
        robot = self.env.vehicle
        road = robot.road
        names = self.names
        front, _ = road.neighbour_vehicles(robot, robot.lane_index)
        gap_ahead = self._gap(robot, front, ahead=True)
        values = {"speed": robot.speed * FT_PER_M, "gap_ahead": gap_ahead}
        if "closing_speed" in names:
            in_range = front is not None and gap_ahead < self.sensor_range_ft
            values["closing_speed"] = (robot.speed - front.speed) * FT_PER_M if in_range else 0.0
        if "lane_index" in names:
            values["lane_index"] = float(robot.lane_index[2])
        if "lane_change_active" in names:
            values["lane_change_active"] = 1.0 if robot.lane_change_active else 0.0
        _from, _to, lane_id = robot.lane_index
        for side, step in (("left", -1), ("right", +1)):
            closing = f"closing_speed_{side}" in names
            if f"gap_ahead_{side}" not in names and f"gap_behind_{side}" not in names and not closing:
                continue
            side_id = lane_id + step
            if 0 <= side_id < len(road.lanes):
                ahead, behind = road.neighbour_vehicles(robot, (_from, _to, side_id))
                values[f"gap_ahead_{side}"] = gap = self._gap(robot, ahead, ahead=True)
                values[f"gap_behind_{side}"] = self._gap(robot, behind, ahead=False)
                if closing:
                    in_range = ahead is not None and gap < self.sensor_range_ft
                    values[f"closing_speed_{side}"] = (robot.speed - ahead.speed) * FT_PER_M if in_range else 0.0
            else:
                values[f"gap_ahead_{side}"] = values[f"gap_behind_{side}"] = 0.0
                values[f"closing_speed_{side}"] = 0.0
        return values
