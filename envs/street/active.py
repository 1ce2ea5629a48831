"""``pharos-street-active-v0``: the street task where looking is an action (paper section 5, issue 16)."""

from __future__ import annotations

from collections.abc import Callable

from envs.active_perception import ActivePerception
from envs.commands import ACCELERATIONS_FTPS2
from envs.percepts import MULTILANE_PERCEPTS, SINGLE_LANE_PERCEPTS, PerceptObservation
from envs.sensors import STREET_PROPRIOCEPTION, STREET_ROAD_SENSORS, STREET_SENSOR_PERCEPTS
from envs.street.config import STREET_PERCEPTS, StreetActiveConfig
from envs.street.task import PharosStreetEnv, StreetPercepts


class PharosStreetActiveEnv(ActivePerception, PharosStreetEnv):
    """
    ``pharos-street-v0`` with active perception: each decision is a perceptual subcycle of requests,
    then one acceleration command.

    ## Description
    The street task (``PharosStreetEnv``: one lane through signals, stop signs, speed signs and bends,
    generated from the seed; zombies that obey the rules; violations counted) with the perceptual
    subcycle of ``pharos-multilane-active-v0`` (``envs.active_perception.ActivePerception``, after
    Whitehead and Ballard 1991): the robot knows its own speed and nothing of the street until it
    asks. The road, the traffic, the rules, the dynamics and the rewards of the commands are
    ``pharos-street-v0``'s, bit for bit on the same seed (the same commands give the same positions
    and rewards, tested). A decision is up to ``active_perception.max_requests`` requests, each
    naming a sensor and returning that sensor's percepts into the observation, then one
    acceleration command, which simulates the decision interval and clears the readings. The issue's
    question on streets: does the agent learn to look at the light when it matters?

    ## Action Space
    ``Discrete(7 + len(sensors))``, one flat space:

    * ``0 .. 6``: ``envs.ACCELERATIONS_FTPS2[i]`` ft/s^2 for 0.5 s, as ``pharos-street-v0``;
    * ``7 + i``: request sensor ``i`` (``env.unwrapped.sensor_names``, ``request_action(name)``).

    Sensors (``envs.sensors.STREET_SENSOR_PERCEPTS``): ``ahead_own_lane`` (gap_ahead, closing_speed),
    ``next_light`` (distance_to_stop_line, stop_line_kind, light_state, light_time: the next stop line
    in range, a light's or a stop sign's), ``next_bend`` (distance_to_bend, bend_advisory_speed),
    ``speed_limit`` (speed_limit); each reads what pharos-street-v0's percept of that name reads now,
    its "none in range" value included (the sensor range, kind 0, the top speed). Default
    (``active_perception.sensors: null``): ``ahead_own_lane`` and the sensors of the percepts the
    road's features make active, as pharos-street-v0's default percepts (the ``intersections``
    preset: ``ahead_own_lane``, ``next_light``; ``mixed``: all four). The lane-side sensors
    (``ahead_left``, ...) may be listed and read NONE_READING: the street has one lane.

    Requests cost ``request_reward`` and ``request_time_s``; one beyond ``max_requests`` is filtered
    (``info["filtered"] == ["too_many_requests"]``, immediate ``excess_request_reward``) and the robot
    holds its speed (0 ft/s^2) for the decision interval, as on ``pharos-multilane-active-v0``.

    ## Observation Space
    ``Box(float32)`` of named percepts (``env.unwrapped.percept_names``): ``speed`` (proprioception,
    read every step), ``gap_ahead`` (when ``ahead_own_lane`` is a sensor), the other sensors'
    percepts in sensor order, then ``requests_made``. A sensor percept not requested in this decision
    reads ``envs.sensors.NONE_READING`` (-1000), below every percept's range.

    ## Rewards
    A command step: ``pharos-street-v0``'s reward (progress, speed limit, collision, time, violation,
    bend speed). A request step: ``request_reward`` (plus, with ``request_time_s`` > 0, the delayed
    terms of the simulated frames, violations and bend speed included); ``info["rewards"]["request"]``
    is 1 on an accepted request. An excess request: ``excess_request_reward`` plus the hold command's.

    ## Starting State
    As ``pharos-street-v0``; the first observation holds only the speed.

    ## Episode End
    As ``pharos-street-v0``: truncated at the road's end or ``max_lap_time_s``, terminated on a
    collision (cross traffic on red, leaving the road in a bend).

    ## Info
    As ``pharos-street-v0`` (``violations``, ``violation_events``, ``left_road``; ``street`` on reset),
    plus ``request``, ``requests`` and ``decision_requests`` as ``pharos-multilane-active-v0``.

    ## Arguments
    ```python
    import gymnasium as gym, envs
    env = gym.make("pharos-street-active-v0", config={"road": {"preset": "intersections"}})
    env.unwrapped.request_action("next_light")  # -> 8
    ```
    All ``pharos-street-v0`` keys except ``percepts`` (must stay null: the sensors decide the
    observation), plus ``active_perception.*`` (``envs.street.config.StreetActivePerceptionConfig``,
    tabled in docs/environment.md).

    ## Version History
    - v0: Initial version (Icarus issue 16).
    """

    config_model = StreetActiveConfig
    settings: StreetActiveConfig
    n_commands = len(ACCELERATIONS_FTPS2)
    proprioception = STREET_PROPRIOCEPTION
    sensor_percepts = STREET_SENSOR_PERCEPTS

    @property
    def sensor_names(self) -> tuple[str, ...]:
        return self.settings.sensor_names()

    def road_percepts(self) -> tuple[PerceptObservation, dict[str, tuple[float, float]]]:
        s = self.settings
        names = (*SINGLE_LANE_PERCEPTS, *STREET_PERCEPTS)
        percepts = StreetPercepts(self, names, s.sensor_range_ft, s.top_speed_ftps, self.lanes_count)
        lanes = PerceptObservation(self, MULTILANE_PERCEPTS, s.sensor_range_ft, s.top_speed_ftps, self.lanes_count)
        bounds = dict(zip(MULTILANE_PERCEPTS, zip(lanes.low, lanes.high)))  # the lane-side gaps' (unread here)
        bounds.update(zip(names, zip(percepts.low, percepts.high)))
        return percepts, bounds

    def sensor_readers(self) -> dict[str, Callable[[], dict[str, float]]]:
        return {name: self._percept_sensor(name) for name in STREET_ROAD_SENSORS}
