"""highway-env ``ActionType`` for Pharos/R commands: decode the index, filter it, hand it to the robot."""

from __future__ import annotations

from gymnasium import spaces
from highway_env.envs.common.action import ActionType

from envs.command_filter import FilterResult, ShieldFacts, filter_command, shield_command
from envs.commands import ACCELERATIONS_FTPS2, LANE_CHANGES, LANE_STEP, decode_command
from envs.robot_vehicle import RobotVehicle
from envs.units import FT_PER_M, ft_to_m


class RobotCommandAction(ActionType):
    """``Discrete(7)`` accelerations, or ``Discrete(21)`` accelerations x lane changes when ``lateral``.

    ``act()`` never raises for an inappropriate command: it filters it (``last_filter``) and executes
    the rest. It raises ValueError only for an index outside the action space (a caller bug).
    With ``shield`` the filter also refuses an acceleration after which a rear-end collision or a
    red-light violation can no longer be avoided (``envs.command_filter.shield_command``), with
    ``shield_stop_signs`` also a stop-sign violation or a start into a stop sign's junction without a
    cross gap; left out, ``shield``, ``shield_leader_braking_ftps2`` and ``shield_stop_signs`` are the
    env's ``filter.*`` keys, so a task's own action type (a subclass built with the first four
    arguments) obeys them too.
    """

    def __init__(
        self,
        env,
        lateral: bool,
        longitudinal_penalty: float,
        lateral_penalty: float,
        shield: bool | None = None,
        shield_leader_braking_ftps2: float | None = None,
        shield_stop_signs: bool | None = None,
    ) -> None:
        super().__init__(env)
        self.lateral = lateral
        options = getattr(getattr(env, "settings", None), "filter", None)  # None: from the env's filter.* keys
        self.shield = bool(getattr(options, "shield", False) if shield is None else shield)
        if shield_leader_braking_ftps2 is None:
            shield_leader_braking_ftps2 = getattr(options, "shield_leader_braking_ftps2", 0.0)
        self.shield_leader_braking_ftps2 = float(shield_leader_braking_ftps2)
        if shield_stop_signs is None:
            shield_stop_signs = getattr(options, "shield_stop_signs", False)
        self.shield_stop_signs = bool(shield_stop_signs)
        self.longitudinal_penalty = float(longitudinal_penalty)
        self.lateral_penalty = float(lateral_penalty)
        self.last_filter = FilterResult(0.0, "keep")

    def space(self) -> spaces.Discrete:
        return spaces.Discrete(len(ACCELERATIONS_FTPS2) * (len(LANE_CHANGES) if self.lateral else 1))

    @property
    def vehicle_class(self) -> type:
        return RobotVehicle

    def check(self, acceleration_ftps2: float, lane_change: str) -> FilterResult:
        """What the filter would make of a decoded command in the robot's current state."""
        robot = self.controlled_vehicle
        result = filter_command(
            acceleration_ftps2,
            lane_change,
            speed_ftps=robot.speed * FT_PER_M,
            lane=robot.lane_index[2],
            lanes_count=len(robot.road.lanes),
            lane_change_active=robot.lane_change_active,
            longitudinal_penalty=self.longitudinal_penalty,
            lateral_penalty=self.lateral_penalty,
        )
        if self.shield:
            shield_command(result, self.shield_facts(), ACCELERATIONS_FTPS2, self.longitudinal_penalty)
        return result

    def shield_facts(self) -> ShieldFacts:
        """The robot's leader in its lane and, on a street, the next signal (or stop sign) ahead, for the shield."""
        robot = self.controlled_vehicle
        road = robot.road
        front_ft = (float(robot.position[0]) + robot.LENGTH / 2) * FT_PER_M
        leader, _ = road.neighbour_vehicles(robot, robot.lane_index)
        leader_gap = leader_speed = None
        if leader is not None:
            leader_gap = (float(leader.position[0]) - leader.LENGTH / 2) * FT_PER_M - front_ft
            leader_speed = float(leader.speed) * FT_PER_M
        line, state, yellow_left = self._signal_ahead(road, front_ft)
        speed_ftps = float(robot.speed) * FT_PER_M
        sign_ft, stopped, gap_enough = None, False, True
        if self.shield_stop_signs:
            sign_ft, stopped, gap_enough = self._stop_sign_ahead(road, front_ft, speed_ftps, robot.LENGTH * FT_PER_M)
        return ShieldFacts(
            speed_ftps=speed_ftps,
            top_speed_ftps=float(robot.top_speed) * FT_PER_M,
            interval_s=1.0 / float(self.env.settings.policy_frequency),
            leader_gap_ft=leader_gap,
            leader_speed_ftps=leader_speed or 0.0,
            leader_braking_ftps2=self.shield_leader_braking_ftps2,
            stop_line_ft=line,
            light_state=state,
            yellow_left_s=yellow_left,
            stop_sign_ft=sign_ft,
            stop_sign_stopped=stopped,
            cross_gap_enough=gap_enough,
        )

    @staticmethod
    def _signal_ahead(road, front_ft: float) -> tuple[float | None, str | None, float]:
        """(ft from the front to the next signal's line, its state, s of yellow left); Nones off streets."""
        street = getattr(road, "street", None)
        line = None if street is None else street.next_stop_line(front_ft)
        if line is None or line.kind != "signal":
            return None, None, 0.0
        state, since = line.light(road.time_s)
        return line.line_ft - front_ft, state, max(line.yellow_s - since, 0.0) if state == "yellow" else 0.0

    @staticmethod
    def _stop_sign_ahead(road, front_ft: float, speed_ftps: float, length_ft: float) -> tuple[float | None, bool, bool]:
        """(ft from the front to the next stop sign's line, its stop recorded, the cross gap enough); (None,
        False, True) when the next stop line is not a stop sign or off streets. The gap is the street's own
        test (``CrossTraffic.gap_enough``, as the zombies and the expert use); always enough without cross traffic."""
        street = getattr(road, "street", None)
        line = None if street is None else street.next_stop_line(front_ft)
        if line is None or line.kind != "stop_sign":
            return None, False, True
        stopped = line.index in road.rules.stopped_at
        cross = getattr(road, "cross", None)
        enough = cross is None or not stopped or cross.gap_enough(line, front_ft, speed_ftps, length_ft)
        return line.line_ft - front_ft, stopped, enough

    def act(self, action) -> None:
        result = self.check(*decode_command(action, lateral=self.lateral))
        self.controlled_vehicle.command(ft_to_m(result.acceleration_ftps2), LANE_STEP[result.lane_change])
        self.last_filter = result

    def get_available_actions(self) -> list[int]:
        """Action indices the filter would accept unchanged right now."""
        return [a for a in range(self.space().n) if not self.check(*decode_command(a, self.lateral)).reasons]
