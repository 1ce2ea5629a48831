"""What the rule-based expert adds on a street (``pharos-street-v0``): lights, stop signs, limits, bends.

It reads the street as it reads the road (through ``env.unwrapped``) and obeys the same rules the
zombies do (envs/street/rules.py), with the robot's own braking:

- a red or yellow light ahead is stopped for if the robot can stop before the line at the
  expert's comfortable deceleration (16.4 ft/s^2, below the hardest command's 20 ft/s^2, so the
  discrete commands have a margin); once it has begun to stop for a line it keeps stopping until the
  light is green (no change of mind when the yellow turns red). Otherwise (a yellow it cannot stop
  for) it drives on: at 44 ft/s that line is at most 59 ft away, 1.3 s, within any yellow >= 2 s;
- a stop sign is stopped at until ``env.road.rules`` records the stop (below ``stop_speed_ftps``
  within ``stop_zone_ft`` before the line);
- stopping is IDM against a standing car just past the line (the front stops about the expert's jam
  distance, 16.4 ft, before it);
- its speed cap at the end of the decision is the highest speed from which braking at 10 ft/s^2
  (``envs.street.rules.ANTICIPATION_DECELERATION_FTPS2``) meets every lower limit and bend advisory
  ahead (``Street.safe_speed_ftps``), so it slows for bends and speed signs before reaching them.
"""

from __future__ import annotations

import weakref

import numpy as np
from highway_env.vehicle.kinematics import Vehicle

from envs.street.rules import ANTICIPATION_DECELERATION_FTPS2, LOOKAHEAD_FT
from envs.units import FT_PER_M, ft_to_m

BOX_MARGIN_FT = 10.0
"""Room the expert wants past a junction's far side before it enters (with cross traffic)."""


class StreetRules:
    """The expert's street decisions; remembers, per road (one per lap), the light it is stopping for."""

    def __init__(self, comfortable_deceleration_ftps2: float) -> None:
        self.deceleration_ftps2 = float(comfortable_deceleration_ftps2)
        self._stopping_for: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()

    def speed_cap_ftps(self, env, interval_s: float) -> float:
        """The highest speed to end this decision with."""
        robot = env.vehicle
        x = float(robot.position[0]) * FT_PER_M
        speed = float(robot.speed) * FT_PER_M
        street = env.street
        return min(  # where it is (a bend it is still in) and where it will be (a sign it will pass)
            street.safe_speed_ftps(x, ANTICIPATION_DECELERATION_FTPS2, LOOKAHEAD_FT),
            street.safe_speed_ftps(x + speed * interval_s, ANTICIPATION_DECELERATION_FTPS2, LOOKAHEAD_FT),
        )

    def stop_acceleration(self, env, model) -> float | None:
        """IDM's acceleration towards the next stop line if the robot must stop there, else None (m/s^2)."""
        robot, road = env.vehicle, env.road
        front = float(robot.position[0]) * FT_PER_M + robot.LENGTH / 2 * FT_PER_M
        line = env.street.next_stop_line(front)
        if line is None or line.line_ft - front > LOOKAHEAD_FT:
            return None
        speed = float(robot.speed) * FT_PER_M
        if line.kind == "stop_sign":
            must = line.index not in road.rules.stopped_at or not self.gap_enough(env, line, front, speed)
        else:
            state, _ = line.light(road.time_s)
            committed = self._stopping_for.get(road) == line.index
            if state == "green":
                must = False
            elif committed:
                must = True
            else:
                must = line.line_ft - front >= speed * speed / (2 * self.deceleration_ftps2)
            if must:
                self._stopping_for[road] = line.index
            elif committed:
                del self._stopping_for[road]
        must = must or self.box_blocked(env, line, front, speed)
        if not must:
            return None
        obstacle = Vehicle(None, np.array([ft_to_m(line.line_ft) + robot.LENGTH / 2, 0.0]), 0.0, 0.0)
        return model.acceleration(model, obstacle)

    @staticmethod
    def gap_enough(env, line, front_ft: float, speed_ftps: float) -> bool:
        """``pharos-street-v1``: the cross gap at a stop sign is enough to go (always, without cross traffic)."""
        cross = getattr(env.road, "cross", None)
        if cross is None:
            return True
        return cross.gap_enough(line, front_ft, speed_ftps, env.vehicle.LENGTH * FT_PER_M)

    @staticmethod
    def box_blocked(env, line, front_ft: float, speed_ftps: float) -> bool:
        """``pharos-street-v1``: the leader would leave the robot standing in a junction with cross traffic
        (its rear less than a car and ``BOX_MARGIN_FT`` past the far side, and slower than the robot could
        stop behind there): wait before the line instead."""
        road = env.road
        cross = getattr(road, "cross", None)
        if cross is None or not cross.lanes_at(line):
            return False
        robot = env.vehicle
        leader, _ = road.neighbour_vehicles(robot, robot.lane_index)
        if leader is None:
            return False
        length_ft = robot.LENGTH * FT_PER_M
        rear_ft = (float(leader.position[0]) - leader.LENGTH / 2) * FT_PER_M
        room_ft = rear_ft - line.end_ft - length_ft - BOX_MARGIN_FT
        leader_speed = float(leader.speed) * FT_PER_M
        return room_ft < 0 and leader_speed < 10.0
