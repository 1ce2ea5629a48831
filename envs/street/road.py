"""A street laid out from its segments: where each stop line, bend and limit is, and how it is drawn.

Vehicles drive along the street's one lane, so their dynamics are the Pharos segment's
(``SegmentRoad``: x is the distance along the street, every existing rule and speed-up holds).
The street's shape exists for the rules (a bend's radius gives its advisory speed) and for the
drawing: ``drawn_network`` is a highway-env ``RoadNetwork`` of ``StraightLane``/``CircularLane``
pieces, and ``pose(x)`` maps a distance along the street to a world position and heading on it.

Bend advisory speed (``advisory_speed_ftps``): the point-mass curve model of highway design,
``v = sqrt(g R (e + f))`` (AASHTO, *A Policy on Geometric Design of Highways and Streets*, 7th ed.
2018, section 3.3.3, eq. 3-8, in US units ``R = V^2 / (15 (e + f))`` with V in mph), with the
design side-friction factor f and superelevation e from the config. Above ``sqrt(g R (e + mu))``,
mu the tyre-road friction (``skid_friction``), the tyres cannot hold the curve: the car leaves the road.
"""

from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
from highway_env.road.lane import CircularLane, LineType, StraightLane
from highway_env.road.road import RoadNetwork

from envs.segment_road import SegmentRoad
from envs.street.config import STANDARD_GRAVITY_FTPS2, _Segment
from envs.units import ft_to_m, m_to_ft

LANE_WIDTH_M = float(StraightLane.DEFAULT_WIDTH)
CROSS_STREET_M = 60.0
"""How far the drawn cross street reaches on either side of a junction."""


def advisory_speed_ftps(radius_ft: float, superelevation: float, side_friction: float) -> float:
    """sqrt(g R (e + f)) in ft/s (AASHTO Green Book eq. 3-8); g = 32.174 ft/s^2."""
    return math.sqrt(STANDARD_GRAVITY_FTPS2 * radius_ft * (superelevation + side_friction))


@dataclass(frozen=True)
class Bend:
    index: int
    start_ft: float
    end_ft: float
    radius_ft: float
    advisory_ftps: float
    skid_ftps: float


@dataclass(frozen=True)
class StopLine:
    """A junction's stop line at ``line_ft``; the junction runs to ``end_ft``. ``kind``: signal or stop_sign."""

    index: int
    kind: str
    line_ft: float
    end_ft: float
    green_s: float = 0.0
    yellow_s: float = 0.0
    red_s: float = 0.0
    offset_s: float = 0.0
    cross_traffic: bool = False

    def light(self, time_s: float) -> tuple[str, float]:
        """(state, seconds in it) at lap time ``time_s``: green, then yellow, then red, repeating;
        at ``time_s`` the cycle is at ``time_s + offset_s``."""
        cycle = self.green_s + self.yellow_s + self.red_s
        u = math.fmod(time_s + self.offset_s, cycle)
        if u < self.green_s:
            return "green", u
        if u < self.green_s + self.yellow_s:
            return "yellow", u - self.green_s
        return "red", u - self.green_s - self.yellow_s


LIGHT_CODES = {"green": 1.0, "yellow": 2.0, "red": 3.0}
"""``light_state`` percept: 0 no light ahead in sensor range, 1 green, 2 yellow, 3 red."""
STOP_LINE_CODES = {"signal": 1.0, "stop_sign": 2.0}
"""``stop_line_kind`` percept: 0 none ahead in sensor range, 1 traffic light, 2 stop sign."""


@dataclass
class Street:
    """The laid-out street: features by distance along it (ft), and the pieces to draw."""

    length_ft: float
    segments: list[_Segment]
    bends: list[Bend] = field(default_factory=list)
    stop_lines: list[StopLine] = field(default_factory=list)
    limit_starts_ft: list[float] = field(default_factory=list)
    limits_ftps: list[float] = field(default_factory=list)
    speed_signs_ft: list[tuple[float, float]] = field(default_factory=list)
    pieces: list[tuple[float, object]] = field(default_factory=list)
    """(start ft, highway-env lane) of every drawn piece along the street, in order."""
    cross_streets: list[StraightLane] = field(default_factory=list)
    _line_fts: list[float] = field(default_factory=list)
    _bend_ends_ft: list[float] = field(default_factory=list)
    """Sorted stop-line and bend-end positions, so the per-frame queries bisect instead of scanning the street."""

    @classmethod
    def build(
        cls,
        segments: list[_Segment],
        length_ft: float,
        start_limit_ftps: float,
        *,
        superelevation: float,
        side_friction: float,
        skid_friction: float,
    ) -> Street:
        street = cls(length_ft=float(length_ft), segments=list(segments))
        street.limit_starts_ft.append(0.0)
        street.limits_ftps.append(float(start_limit_ftps))
        at = 0.0
        position = np.zeros(2)
        heading = 0.0
        for i, seg in enumerate(segments):
            length = seg.length_along_ft
            if seg.kind == "bend":
                radius = float(seg.radius_ft)
                street.bends.append(
                    Bend(
                        i,
                        at,
                        at + length,
                        radius,
                        advisory_speed_ftps(radius, superelevation, side_friction),
                        advisory_speed_ftps(radius, superelevation, skid_friction),
                    )
                )
            elif seg.kind in ("signal", "stop_sign"):
                timing = {}
                if seg.kind == "signal":
                    timing = dict(
                        green_s=float(seg.green_s),
                        yellow_s=float(seg.yellow_s),
                        red_s=float(seg.red_s),
                        offset_s=float(seg.offset_s),
                        cross_traffic=bool(seg.cross_traffic),
                    )
                street.stop_lines.append(StopLine(i, seg.kind, at, at + length, **timing))
            limit = getattr(seg, "speed_limit_ftps", None)
            if limit is not None:
                street._set_limit(at, float(limit))
                if seg.kind == "speed_sign":
                    street.speed_signs_ft.append((at, float(limit)))
            if length > 0:
                position, heading = street._draw_piece(seg, at, position, heading)
            at += length
        if at < length_ft:
            street._draw_straight(at, length_ft - at, position, heading, junction=False)
        street._line_fts = [line.line_ft for line in street.stop_lines]
        street._bend_ends_ft = [bend.end_ft for bend in street.bends]
        return street

    def _set_limit(self, at_ft: float, limit_ftps: float) -> None:
        if self.limit_starts_ft[-1] == at_ft:
            self.limits_ftps[-1] = limit_ftps
        else:
            self.limit_starts_ft.append(at_ft)
            self.limits_ftps.append(limit_ftps)

    # ---------------------------------------------------------------- drawing
    def _draw_piece(self, seg: _Segment, at_ft: float, position, heading: float):
        if seg.kind != "bend":
            junction = seg.kind in ("signal", "stop_sign")
            return self._draw_straight(at_ft, seg.length_along_ft, position, heading, junction=junction)
        radius = ft_to_m(float(seg.radius_ft))
        angle = math.radians(float(seg.angle_deg))
        right = seg.direction == "right"  # on screen (y down) a right turn increases the heading
        side = heading + (math.pi / 2 if right else -math.pi / 2)
        center = position + radius * np.array([math.cos(side), math.sin(side)])
        start_phase = heading - math.pi / 2 if right else heading + math.pi / 2
        end_phase = start_phase + (angle if right else -angle)
        lane = CircularLane(
            center,
            radius,
            start_phase,
            end_phase,
            clockwise=right,
            line_types=(LineType.CONTINUOUS, LineType.CONTINUOUS),
        )
        self.pieces.append((at_ft, lane))
        return lane.position(lane.length, 0.0), heading + (angle if right else -angle)

    def _draw_straight(self, at_ft: float, length_ft: float, position, heading: float, *, junction: bool):
        direction = np.array([math.cos(heading), math.sin(heading)])
        end = position + ft_to_m(length_ft) * direction
        lines = (LineType.NONE, LineType.NONE) if junction else (LineType.CONTINUOUS, LineType.CONTINUOUS)
        lane = StraightLane(position.copy(), end, line_types=lines)
        self.pieces.append((at_ft, lane))
        if junction:
            middle = (position + end) / 2
            across = np.array([-direction[1], direction[0]])
            for sign in (-1.0, 1.0):  # the cross street's two lanes, one each way
                offset = middle + sign * (LANE_WIDTH_M / 2) * direction
                self.cross_streets.append(
                    StraightLane(
                        offset - sign * CROSS_STREET_M * across,
                        offset + sign * CROSS_STREET_M * across,
                        line_types=(LineType.CONTINUOUS, LineType.STRIPED)
                        if sign > 0
                        else (LineType.NONE, LineType.CONTINUOUS),
                    )
                )
        return end, heading

    def drawn_network(self) -> RoadNetwork:
        """The street as highway-env lanes (what the renderer draws)."""
        network = RoadNetwork()
        for i, (_, lane) in enumerate(self.pieces):
            network.add_lane(f"p{i}", f"p{i + 1}", lane)
        for i, lane in enumerate(self.cross_streets):
            network.add_lane(f"x{i}", f"x{i}'", lane)
        return network

    def pose(self, x_m: float, lateral_m: float = 0.0) -> tuple[np.ndarray, float]:
        """World position and heading of the point ``x_m`` along the street, ``lateral_m`` to its right."""
        starts = [ft_to_m(start) for start, _ in self.pieces]
        i = max(bisect_right(starts, x_m) - 1, 0)
        lane = self.pieces[i][1]
        s = x_m - starts[i]
        if isinstance(lane, StraightLane) and s > lane.length:  # beyond the end: straight on
            return lane.position(s, lateral_m), lane.heading_at(lane.length)
        return lane.position(s, lateral_m), float(lane.heading_at(s))

    # ---------------------------------------------------------------- queries (ft)
    def limit_at(self, x_ft: float) -> float:
        return self.limits_ftps[max(bisect_right(self.limit_starts_ft, x_ft) - 1, 0)]

    def next_stop_line(self, front_ft: float) -> StopLine | None:
        """The first stop line at or ahead of ``front_ft``."""
        i = bisect_left(self._line_fts, front_ft)
        return self.stop_lines[i] if i < len(self.stop_lines) else None

    def previous_stop_line(self, front_ft: float) -> StopLine | None:
        """The last stop line behind ``front_ft`` (the one whose junction the robot may be in)."""
        i = bisect_left(self._line_fts, front_ft) - 1
        return self.stop_lines[i] if i >= 0 else None

    def stop_lines_from(self, x_ft: float) -> Iterator[StopLine]:
        """The stop lines at or ahead of ``x_ft``, in order (a bisection, then one line per step taken)."""
        for i in range(bisect_left(self._line_fts, x_ft), len(self.stop_lines)):
            yield self.stop_lines[i]

    def bend_at_or_ahead(self, x_ft: float) -> Bend | None:
        """The bend ``x_ft`` is in, else the next one ahead."""
        i = bisect_right(self._bend_ends_ft, x_ft)
        return self.bends[i] if i < len(self.bends) else None

    def safe_speed_ftps(self, x_ft: float, deceleration_ftps2: float, horizon_ft: float) -> float:
        """The highest speed at centre position ``x_ft`` from which braking at ``deceleration_ftps2``
        meets every limit and bend advisory within ``horizon_ft`` ahead (sqrt(v_next^2 + 2 b d), d to the
        sign or the bend's start; both rules apply from the frame the car's centre passes them)."""
        safe = self.limit_at(x_ft)
        starts, limits = self.limit_starts_ft, self.limits_ftps
        for i in range(bisect_right(starts, x_ft), len(starts)):  # the limits ahead, in order, until the horizon
            d = starts[i] - x_ft
            if d > horizon_ft:
                break
            if d > 0:
                safe = min(safe, math.sqrt(limits[i] * limits[i] + 2 * deceleration_ftps2 * d))
        for i in range(bisect_right(self._bend_ends_ft, x_ft), len(self.bends)):  # from the one x_ft is in or before
            bend = self.bends[i]
            if bend.start_ft - x_ft > horizon_ft:
                break
            d = max(bend.start_ft - x_ft, 0.0)
            safe = min(safe, math.sqrt(bend.advisory_ftps**2 + 2 * deceleration_ftps2 * d))
        return safe


class StreetRoad(SegmentRoad):
    """The street's one lane as a ``SegmentRoad`` (dynamics along x), plus the street and its lap clock.

    ``step`` first sets the robot's speed limit to the one where it is (a speed sign acts from the
    frame the robot passes it), then steps the vehicles, then the cross traffic (v1), then lets ``rules``
    (envs/street/rules.py) see the frame: lights, stop signs, bends.
    """

    def __init__(self, street: Street, np_random=None, record_history: bool = False) -> None:
        super().__init__(1, ft_to_m(street.length_ft), np_random=np_random, record_history=record_history)
        self.street = street
        self.time_s = 0.0
        self.rules = None
        self.cross = None
        """``pharos-street-v1``'s cross traffic (envs/street/cross_traffic.py), run after the street's vehicles."""

    def step(self, dt: float) -> None:
        robot = self.robot
        if robot is not None:
            robot.speed_limit = ft_to_m(self.street.limit_at(m_to_ft(robot.position[0])))
        super().step(dt)
        self.time_s += dt
        if self.cross is not None and robot is not None:
            self.cross.frame(self, dt)
        if self.rules is not None:
            self.rules.after_frame(self, dt)
