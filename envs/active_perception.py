"""Active perception: perceptual requests as actions (paper section 5, after Whitehead and Ballard 1991).

``ActivePerception`` is the perceptual subcycle, a mixin put before a Pharos/R task class:
``pharos-multilane-active-v0`` (``PharosMultilaneActiveEnv``, here) on pharos-multilane-v1 and
``pharos-street-active-v0`` (``envs.street.active``) on pharos-street-v0. A task says which
commands come first (``n_commands``), what it reads without a request (``proprioception``), what
each sensor returns (``sensor_percepts``) and which sensors its road can read (``sensor_readers``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
from gymnasium import spaces

from envs.command_filter import FilterResult
from envs.commands import ACCELERATIONS_FTPS2, LANE_CHANGES, action_index
from envs.env_config import MultilaneActiveConfig
from envs.multilane_task import PharosMultilaneV1Env
from envs.percepts import MULTILANE_PERCEPTS, PerceptObservation
from envs.pharos_env import LAP_TIME_EPS_S
from envs.rewards import delayed_reward_terms, weighted_delayed_reward
from envs.sensors import NONE_READING, PROPRIOCEPTION, ROAD_SENSORS, SENSOR_PERCEPTS, STREET_PERCEPT_BOUNDS
from envs.units import FT_PER_M

N_COMMANDS = len(ACCELERATIONS_FTPS2) * len(LANE_CHANGES)
"""The 21 driving commands come first in the flat action space, numbered as in pharos-multilane-v1."""

TOO_MANY_REQUESTS = "too_many_requests"
"""``info["filtered"]`` reason of a request beyond ``active_perception.max_requests``."""

HOLD_COMMAND = (0.0, "keep")
"""What the robot does on a decision whose subcycle ran out of requests: hold speed and lane."""


class ActivePerception:
    """The perceptual subcycle of an active-perception task: put it before the task class
    (``class Env(ActivePerception, Task)``) and set the class attributes below.

    Actions ``0 .. n_commands - 1`` are the task's commands (``super().step``, unchanged), then one
    request per sensor (``active_perception.sensors``). The observation is the proprioception, the
    readings of this decision's requests (NONE_READING where unread) and ``requests_made``; a
    command clears the readings. The settings need an ``active_perception`` section
    (``envs.env_config.ActivePerceptionConfig``). See ``PharosMultilaneActiveEnv`` for the full contract.
    """

    n_commands: int
    """How many driving commands the task has (they come first in the action space)."""
    proprioception: tuple[str, ...] = PROPRIOCEPTION
    """Percepts read at every step without a request, "speed" first."""
    sensor_percepts: Mapping[str, tuple[str, ...]] = SENSOR_PERCEPTS
    """Sensor name -> the percepts it returns (the requestable names: ``active_perception.sensors``)."""

    # ------------------------------------------------------------------ spaces
    @property
    def sensor_names(self) -> tuple[str, ...]:
        """The requestable sensors, in action order (action ``n_commands + i`` requests ``sensor_names[i]``)."""
        return tuple(self.settings.active_perception.sensors)

    def request_action(self, sensor: str) -> int:
        """The action index that requests ``sensor``; ValueError naming the sensors for an unknown one."""
        if sensor not in self.sensor_names:
            raise ValueError(f"no sensor {sensor!r} here; the sensors are {list(self.sensor_names)}")
        return self.n_commands + self.sensor_names.index(sensor)

    @property
    def perceptual_actions(self) -> tuple[int, ...]:
        """Action indices of the requests (an agent reads these to tell looking from driving)."""
        return tuple(range(self.n_commands, self.n_commands + len(self.sensor_names)))

    @property
    def request_percepts(self) -> dict[int, tuple[str, ...]]:
        """Request action -> the percepts it reads (an agent tells from these whether it has looked)."""
        return {self.n_commands + i: self.sensor_percepts[name] for i, name in enumerate(self.sensor_names)}

    none_reading = NONE_READING
    """The reading of a percept not requested this decision (``envs.sensors.NONE_READING``)."""

    @property
    def max_requests(self) -> int:
        return int(self.settings.active_perception.max_requests)

    def road_percepts(self) -> tuple[PerceptObservation, dict[str, tuple[float, float]]]:
        """The observation type the sensors read from (its ``values()``), and the Box bounds of every
        percept a sensor or the proprioception can return."""
        raise NotImplementedError

    def define_spaces(self) -> None:
        super().define_spaces()
        sensed: list[str] = []
        for sensor in self.sensor_names:
            sensed += [p for p in self.sensor_percepts[sensor] if p not in sensed]
        first = ["gap_ahead"] if "gap_ahead" in sensed else []
        speed, *own = self.proprioception
        names = [speed, *first, *(p for p in sensed if p not in first), *own]
        self._road_percepts, bounds = self.road_percepts()
        bounds["requests_made"] = (0.0, float(self.max_requests))
        self._names = (*names, "requests_made")
        self._sensed = frozenset(sensed)
        low = np.array([NONE_READING if n in self._sensed else bounds[n][0] for n in self._names], dtype=np.float32)
        high = np.array([bounds[n][1] for n in self._names], dtype=np.float32)
        self.observation_space = spaces.Box(low=low, high=high, dtype=np.float32)
        self.action_space = spaces.Discrete(self.n_commands + len(self.sensor_names))
        self._readings: dict[str, float] = {}
        self._requests: list[str] = []

    @property
    def percept_names(self) -> tuple[str, ...]:
        return self._names

    @property
    def sensed_percepts(self) -> tuple[str, ...]:
        """The percepts a sensor returns (they read ``none_reading`` until it is asked), in observation order."""
        return tuple(n for n in self._names if n in self._sensed)

    none_reading = NONE_READING
    """What a sensed percept reads before its sensor is asked (an agent's bins give it a bin of its own)."""

    def sensor_readers(self) -> dict[str, Callable[[], dict[str, float]]]:
        """Sensor name -> a function returning its percepts now, for the sensors this road has."""
        raise NotImplementedError

    def _percept_sensor(self, name: str) -> Callable[[], dict[str, float]]:
        """A reader of sensor ``name``'s percepts from ``road_percepts()``' values now."""
        percepts = self.sensor_percepts[name]

        def read() -> dict[str, float]:
            values = self._road_percepts.values()
            return {p: values[p] for p in percepts}

        return read

    def _observe(self) -> np.ndarray:
        robot = self.vehicle
        own = {
            "speed": robot.speed * FT_PER_M,
            "lane_index": float(robot.lane_index[2]),
            "lane_change_active": 1.0 if robot.lane_change_active else 0.0,
            "requests_made": float(len(self._requests)),
        }
        values = [own[n] if n in own else self._readings.get(n, NONE_READING) for n in self._names]
        # A sensor percept's low bound is NONE_READING, so clipping keeps "none" and bounds the readings.
        return np.clip(np.array(values, dtype=np.float32), self.observation_space.low, self.observation_space.high)

    # ------------------------------------------------------------------ episode
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        _obs, info = super().reset(seed=seed, options=options)
        self._readings, self._requests = {}, []
        info["rewards"]["request"] = 0.0
        return self._observe(), {**info, **self._request_info(None)}

    def step(self, action):
        """A command (``0 .. n_commands - 1``) ends the decision as the task's step does; a request
        (``n_commands ..``) reads one sensor."""
        self._check_open()
        index = action_index(action, int(self.action_space.n))
        if index < self.n_commands:
            return self._command(index)
        return self._request(self.sensor_names[index - self.n_commands])

    def _command(self, action: int, *, excess: bool = False):
        requests = list(self._requests)
        _obs, reward, terminated, truncated, info = super().step(action)
        info["rewards"]["request"] = 0.0
        if excess:
            info["filtered"] = [TOO_MANY_REQUESTS, *info["filtered"]]
            penalty = float(self.settings.active_perception.excess_request_reward)
            info["immediate_penalty"] += penalty
            reward += penalty
        self._readings, self._requests = {}, []
        info.update(self._request_info(None), requests=requests, decision_requests=len(requests))
        return self._observe(), float(reward), terminated, truncated, info

    def _request(self, sensor: str):
        if self.road is None or self.vehicle is None:
            raise RuntimeError("call reset() before step()")
        if len(self._requests) >= self.max_requests:
            return self._command(self.encode_command(*HOLD_COMMAND), excess=True)
        if self._lap_over:
            return super().step(0)  # raises ResetNeeded
        a = self.settings.active_perception
        robot = self.vehicle
        self.action_type.last_filter = FilterResult(robot.commanded_acceleration * FT_PER_M, "keep")
        frames = round(a.request_time_s * self.settings.simulation_frequency)
        terms = dict.fromkeys(self._last_terms, 0.0)
        terminated = truncated = False
        task_reward = None
        if frames:
            x0 = float(robot.position[0])
            above_before = robot.time_above_limit
            for _ in range(frames):
                self.road.act()
                self.road.step(self._frame_dt_s)
                self.steps += 1
            self.time += frames * self._frame_dt_s
            terms = delayed_reward_terms(
                (float(robot.position[0]) - x0) * FT_PER_M, robot.time_above_limit - above_before, robot.crashed
            )
            if self.settings.time_reward:
                terms["time"] = frames * self._frame_dt_s
            terminated = bool(robot.crashed)
            truncated = not terminated and (
                robot.position[0] * FT_PER_M >= self.segment_length_ft
                or self.lap_time_s >= self.max_lap_time_s - LAP_TIME_EPS_S
            )
            self._lap_over = terminated or truncated
            task_terms = self._task_terms()  # pharos-street-v0's violations and bend speed in those frames
            if task_terms:
                terms.update(task_terms)
                task_reward = sum(weight * task_terms[name] for name, weight in self._task_weights().items())
        reader = self.sensor_readers().get(sensor)
        unread = dict.fromkeys(self.sensor_percepts[sensor], NONE_READING)
        self._readings.update(reader() if reader is not None else unread)
        self._requests.append(sensor)
        self._last_terms = {**terms, "request": 1.0}
        reward = float(a.request_reward) + (weighted_delayed_reward(terms, self.settings) if frames else 0.0)
        if task_reward is not None:
            reward += task_reward
        info = self._info(None)
        info.update(self._request_info(sensor))
        return self._observe(), reward, terminated, bool(truncated), info

    def _request_info(self, sensor: str | None) -> dict:
        return {"request": sensor, "requests": list(self._requests), "decision_requests": len(self._requests)}

    def get_available_actions(self) -> list[int]:
        """The commands the filter would accept, and the requests while the subcycle has room."""
        room = len(self._requests) < self.max_requests
        return super().get_available_actions() + (list(self.perceptual_actions) if room else [])


class PharosMultilaneActiveEnv(ActivePerception, PharosMultilaneV1Env):
    """
    ``pharos-multilane-v1`` with active perception: each decision is a perceptual subcycle of requests,
    then one driving command.

    ## Description
    The paper (section 5) calls Icarus' perception passive ("the same perceptual requests at each time
    step") and points to Whitehead and Ballard (1991, "Learning to perceive and act by trial and error",
    Machine Learning 7: 45-83), whose agent learns where to look as well as what to do, in a
    perceptual subcycle of several perceptual actions before each overt action. Here the road, the
    traffic (v1's seeded random traffic), the dynamics and the command filter are
    ``pharos-multilane-v1``'s, bit for bit on the same seed; what changes is that the robot sees
    nothing of the road until it asks. A decision is: up to ``active_perception.max_requests``
    requests, each naming a sensor and returning that sensor's few percepts into the observation,
    then one driving command, which simulates the decision interval and clears the readings.

    ## Action Space
    ``Discrete(21 + len(sensors))``, one flat space (so SB3's DQN uses it unchanged):

    * ``0 .. 20``: the driving commands of ``pharos-multilane-v1`` (``encode_command``, ``decode_command``);
    * ``21 + i``: request ``active_perception.sensors[i]`` (``env.unwrapped.request_action(name)``;
      ``env.unwrapped.sensor_names``). Default sensors: ``ahead_own_lane`` (gap_ahead, closing_speed),
      ``ahead_left``, ``behind_left``, ``ahead_right``, ``behind_right`` (one gap each).

    A request costs ``request_reward`` and ``request_time_s`` of simulated time (default 0: the traffic
    waits). A request beyond ``max_requests`` in one decision is filtered as an inappropriate command
    is (paper section 2): ``info["filtered"] == ["too_many_requests"]``, the immediate
    ``excess_request_reward``, no reading, and the decision ends with the robot holding its speed and
    lane (0 ft/s^2, keep) for the decision interval, so every decision ends after at most
    ``max_requests + 1`` steps. Repeating a request reads the sensor again (and pays again).

    ## Observation Space
    ``Box(float32)`` of named percepts (``env.unwrapped.percept_names``): ``speed``, then the
    sensors' percepts in the order of ``sensors`` (with ``gap_ahead`` second when ``ahead_own_lane``
    is a sensor, as in every Pharos/R task), ``lane_index``, ``lane_change_active`` and
    ``requests_made`` (this decision's accepted requests). ``speed``, ``lane_index`` and
    ``lane_change_active`` are proprioception, read every step without a request. A sensor percept
    not requested in this decision reads ``envs.sensors.NONE_READING`` (-1000), below every
    percept's range; so does a sensor the road does not have (``next_light``, ``next_bend`` on this
    highway), which never raises. The readings are this decision's only: the command clears them.

    ## Rewards
    A command step: ``pharos-multilane-v1``'s reward. A request step: ``request_reward`` (plus, with
    ``request_time_s`` > 0, the delayed terms of the simulated frames: progress, speed limit,
    collision, time); ``info["rewards"]["request"]`` is 1 on an accepted request, else 0. An excess
    request: ``excess_request_reward`` plus the hold command's delayed terms.

    ## Starting State
    As ``pharos-multilane-v1``; the first observation holds only proprioception.

    ## Episode End
    As ``pharos-multilane-v1``: truncated at the segment's end or the lap-time limit, terminated on
    collision (a request with ``request_time_s`` > 0 can end the lap too).

    ## Info
    As ``pharos-multilane-v1``, plus ``request`` (the sensor name of a request step, else None),
    ``requests`` (this decision's accepted requests so far, a list of names; on a command step the
    whole decision's) and ``decision_requests`` (their count).

    ## Arguments
    ```python
    import gymnasium as gym, envs
    env = gym.make("pharos-multilane-active-v0", config={"active_perception": {"max_requests": 2}})
    env.unwrapped.request_action("ahead_own_lane")  # -> 21
    ```
    All ``pharos-multilane-v1`` keys except ``percepts`` (must stay at its default: the sensors
    decide the observation), plus ``active_perception.*`` (``envs.env_config.ActivePerceptionConfig``,
    tabled in docs/environment.md).

    ## Adding sensors (the street scenarios)
    The subcycle is ``ActivePerception``'s (this module), shared with ``pharos-street-active-v0``
    (``envs.street.active``), which reads ``next_light`` and ``next_bend`` on its street. A task
    returns a reader for each sensor its road has from ``sensor_readers()``; a configured sensor
    without a reader reads NONE_READING.

    ## Version History
    - v0: Initial version (Icarus issue 16).
    """

    config_model = MultilaneActiveConfig
    settings: MultilaneActiveConfig
    n_commands = N_COMMANDS

    def road_percepts(self) -> tuple[PerceptObservation, dict[str, tuple[float, float]]]:
        s = self.settings
        percepts = PerceptObservation(self, MULTILANE_PERCEPTS, s.sensor_range_ft, s.top_speed_ftps, self.lanes_count)
        bounds = dict(zip(MULTILANE_PERCEPTS, zip(percepts.low, percepts.high)))
        bounds.update(STREET_PERCEPT_BOUNDS)
        return percepts, bounds

    def sensor_readers(self) -> dict[str, Callable[[], dict[str, float]]]:
        return {name: self._percept_sensor(name) for name in ROAD_SENSORS}
