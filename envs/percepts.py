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

from envs.quoting import shown
from envs.units import FT_PER_M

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
        raise ValueError(f"config key 'percepts' must start with 'speed', 'gap_ahead', got {shown(names)}")
    for name in names:
        if name not in allowed:
            hint = "" if name not in MULTILANE_PERCEPTS else " (multi-lane only)"
            raise ValueError(f"config key 'percepts': unknown percept {shown(name)}{hint}; choose from {list(allowed)}")
    if len(set(names)) != len(names):
        raise ValueError(f"config key 'percepts' lists a percept twice: {shown(names)}")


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


# Default bins ------------------------------------------------------------------------------------
# What Icarus uses on these envs when its config gives no discretizer (``agent: {algorithm: icarus}``):
# the bins of the shipped configs, so a bare config learns as the documented ones do.

ACCEL_SPEED_BINS = {"low": -1.25, "high": 121.25, "bins": 49}
"""configs/accel.yaml: speeds from rest are multiples of 2.5 ft/s (5 ft/s^2 for 0.5 s); one bin per
reachable speed, centred on it, so 65 ft/s (the best below the 66 ft/s limit) and 67.5 ft/s differ."""

MULTILANE_SPEED_BINS = [0, 10, 20, 30, 40, 50, 58.75, 63.75, 66, 71.25, 80, 100, 121]
"""configs/icarus_multilane.yaml and configs/multilane_subsumption.yaml: coarse below the zombies'
40/50 ft/s, fine around the 66 ft/s limit; 12 bins keep the multi-lane table small."""

CLOSING_SPEED_BINS = [-100, -10, -2.5, 2.5, 10, 100]
"""configs/accel_slow_leader.yaml: opening fast/slowly, about equal (within one 2.5 ft/s step), closing."""

CLOSING_SPEED_FINE_BINS = [-100, -10, -2.5, 2.5, 5, 10, 20, 100]
"""``fine_gap_bins``: closing split at 5, 10 and 20 ft/s, where a rear-end at a short gap is decided."""

GAP_AHEAD_EDGES_FT = (0, 25, 50, 100, 200, 350)
"""configs/accel.yaml's gap edges below the sensor range; a last bin holds "nothing in range"."""

SIDE_GAP_AHEAD_EDGES_FT = (0, 0.5, 50, 200)
SIDE_GAP_BEHIND_EDGES_FT = (0, 0.5, 30)
"""configs/icarus_multilane.yaml: 0 (no lane, or a car alongside) is its own bin."""

FINE_GAP_AHEAD_EDGES_FT = (0, 5, 10, 15, 20, 25, 35, 50, 100, 200, 350)
FINE_SIDE_GAP_AHEAD_EDGES_FT = (0, 0.5, 10, 25, 50, 200)
FINE_SIDE_GAP_BEHIND_EDGES_FT = (0, 0.5, 10, 30)
"""``fine_gap_bins``: 5-10 ft bins below 50 ft of gap (the default's first bin lumps 0-25 ft ahead, its side
bins 1 ft with 49 ft); 0 alone as before."""


def _below_range(edges, sensor_range_ft: float) -> list[float]:
    return [float(e) for e in edges if e < sensor_range_ft - 0.1]


def default_discretizer(
    percepts, *, sensor_range_ft: float = 500.0, lanes_count: int = 1, multilane: bool = False, fine: bool = False
) -> dict[str, list[float] | dict[str, float]]:
    """Icarus' default bins for these percepts (a discretizer mapping, ``icarus.interface``).

    Per percept (the shipped configs' bins, for the default 500 ft sensor range):

    * ``speed``: ``ACCEL_SPEED_BINS`` (49 bins of 2.5 ft/s) on the one-lane task,
      ``MULTILANE_SPEED_BINS`` (12 bins) with ``multilane``;
    * ``gap_ahead``: ``[0, 25, 50, 100, 200, 350, R - 0.1, R + 1]`` for sensor range ``R``
      (the edges below ``R``; the last bin is "nothing in range", which reads ``R``);
    * ``closing_speed``: ``CLOSING_SPEED_BINS``;
    * ``lane_index``: one bin per lane (edges at -0.5, 0.5, ...);
    * ``gap_ahead_left``/``_right``: ``[0, 0.5, 50, 200, R + 1]``; ``gap_behind_left``/``_right``:
      ``[0, 0.5, 30, R + 1]``;
    * ``lane_change_active``: not discretised (left out, as in the shipped configs: a lane
      change lasts about three decisions and the lane gaps already show it);
    * ``closing_speed_left``/``_right``: ``CLOSING_SPEED_FINE_BINS``.

    ``fine`` (config key ``fine_gap_bins``): the gaps' ``FINE_*_EDGES_FT`` and ``CLOSING_SPEED_FINE_BINS``.
    """
    r = float(sensor_range_ft)
    ahead_edges = FINE_GAP_AHEAD_EDGES_FT if fine else GAP_AHEAD_EDGES_FT
    side_ahead = [*_below_range(FINE_SIDE_GAP_AHEAD_EDGES_FT if fine else SIDE_GAP_AHEAD_EDGES_FT, r), r + 1]
    side_behind = [*_below_range(FINE_SIDE_GAP_BEHIND_EDGES_FT if fine else SIDE_GAP_BEHIND_EDGES_FT, r), r + 1]
    table: dict[str, list[float] | dict[str, float]] = {
        "speed": list(MULTILANE_SPEED_BINS) if multilane else dict(ACCEL_SPEED_BINS),
        "gap_ahead": [*_below_range(ahead_edges, r), r - 0.1, r + 1],
        "closing_speed": list(CLOSING_SPEED_FINE_BINS if fine else CLOSING_SPEED_BINS),
        "closing_speed_left": list(CLOSING_SPEED_FINE_BINS),
        "closing_speed_right": list(CLOSING_SPEED_FINE_BINS),
        "lane_index": [i - 0.5 for i in range(int(lanes_count) + 1)],
        "gap_ahead_left": side_ahead,
        "gap_ahead_right": list(side_ahead),
        "gap_behind_left": side_behind,
        "gap_behind_right": list(side_behind),
    }
    return {name: table[name] for name in percepts if name in table}
