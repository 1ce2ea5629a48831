"""What every Pharos/R task shares: the segment, the robot, zombies, laps, filtering, rewards, info.

The task classes (``acceleration_task``, ``multilane_task``, ``street.task`` and the active variants)
set their defaults and docstrings and add what is theirs (lanes, street rules, perceptual requests).
Built on highway-env's ``AbstractEnv``: ``Road``/``RoadNetwork``/``StraightLane`` for the segment,
``ControlledVehicle`` for the robot, ``IDMVehicle`` for the zombies, ``EnvViewer`` for frames.
"""

from __future__ import annotations

import copy
import functools
from collections.abc import Mapping

import gymnasium as gym
from gymnasium.error import ClosedEnvironmentError, ResetNeeded
from highway_env.envs.common.abstract import AbstractEnv

from envs.command_action import RobotCommandAction
from envs.commands import ACCELERATIONS_FTPS2, decode_command, encode_command
from envs.config_validation import merged, validated
from envs.env_config import PharosConfig
from envs.laps import lap_completed
from envs.percepts import PerceptObservation
from envs.rewards import REWARD_TERMS, delayed_reward_terms, weighted_delayed_reward
from envs.robot_vehicle import RobotVehicle
from envs.segment_road import SegmentRoad
from envs.traffic import LapTraffic, draw_traffic
from envs.units import FT_PER_M, ft_to_m
from envs.zombie_vehicle import ZombieVehicle
from icarus_common.errors import ConfigError, short_repr

LAP_TIME_EPS_S = 1e-9


@functools.cache
def _defaults(model: type[PharosConfig]) -> dict:
    """A config model's defaults as a dict, built once per model (highway-env asks on every construction)."""
    return model().model_dump()


class PharosEnv(AbstractEnv):
    """Base class; see ``PharosAccelEnv`` and ``PharosMultilaneEnv`` for the documented tasks."""

    LATERAL = False
    """True: the command set includes lane changes (Discrete(21))."""
    config_model: type[PharosConfig] = PharosConfig
    """The task's config model: its fields are the config keys, with their defaults and bounds."""
    settings: PharosConfig
    percept_observation: type[PerceptObservation] = PerceptObservation
    """The observation type computing the percepts (``pharos-street-v0`` adds the street's)."""

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 4}

    @classmethod
    def default_config(cls) -> dict:
        """The full default config: the task's ``config_model`` defaults (feet and seconds).

        highway-env's "observation", "action", "other_vehicles_type", "manual_control" and
        "neighbour_vehicles_connected_lanes" are left out: this env defines its own observation
        (percepts), action (filtered commands) and traffic, so those keys would be silently ignored.
        """
        return copy.deepcopy(_defaults(cls.config_model))

    @classmethod
    def check_config(cls, config: dict) -> PharosConfig:
        """The validated settings of a full config dict; ValueError naming the key for any unknown
        key, out-of-range value or inconsistent combination."""
        return validated(cls.config_model, config)

    def configure(self, config: dict | None) -> None:
        """Deep-merge ``config`` into the current config (nested dicts key by key), then validate.

        ``self.config`` stays highway-env's plain dict (its renderer reads it); ``self.settings`` is
        the same config as the typed model this env reads its own keys from. A change made to
        ``self.config`` directly (highway-env's ``env.unwrapped.config[key] = value``) is validated
        and applied at the next ``reset()``.
        """
        delta = config or {}
        if not isinstance(delta, Mapping):
            raise ConfigError(f"must be a dict, got {short_repr(delta)}", key="config")
        self.settings = self.check_config(merged(self.config, delta))
        self.config = self.settings.model_dump()
        super().configure(None)  # highway-env's offscreen_rendering default and deprecation warning
        self._configured = copy.deepcopy(self.config)
        s = self.settings  # what every step needs, computed once (the v0 code's expressions)
        self._decision_interval_s = 1.0 / s.policy_frequency
        self._frames_per_decision = round(s.simulation_frequency / s.policy_frequency)
        self._frame_dt_s = 1.0 / s.simulation_frequency

    # ------------------------------------------------------------------ spaces
    @property
    def lanes_count(self) -> int:
        return 1

    def initial_lane(self) -> int:
        return 0

    def define_spaces(self) -> None:
        s = self.settings
        self.observation_type = self.percept_observation(
            self, s.percept_names(), s.sensor_range_ft, s.top_speed_ftps, self.lanes_count
        )
        self.action_type = RobotCommandAction(
            self,
            self.LATERAL,
            s.longitudinal_filter_reward,
            s.lateral_filter_reward,
            shield=s.filter.shield,
            shield_leader_braking_ftps2=s.filter.shield_leader_braking_ftps2,
            shield_stop_signs=s.filter.shield_stop_signs,
        )
        self.observation_space = self.observation_type.space()
        self.action_space = self.action_type.space()

    @property
    def percept_names(self) -> tuple[str, ...]:
        """Names of the observation's components, in order; [0] "speed" (ft/s), [1] "gap_ahead" (ft)."""
        return self.observation_type.names

    # Task facts an agent picks its default bins from (``icarus.default_bins``; the bins are the agent's).
    road_kind = "highway"
    """``"highway"`` (the accel and multi-lane ids) or ``"street"`` (the street ids)."""

    @property
    def sensor_range_ft(self) -> float:
        """How far the gap percepts see: a gap beyond it, or no car, reads this."""
        return float(self.settings.sensor_range_ft)

    @property
    def lane_changes(self) -> bool:
        """Whether the robot's commands change lanes (the multi-lane ids)."""
        return bool(self.LATERAL)

    @property
    def fine_gap_bins(self) -> bool:
        """The ``fine_gap_bins`` config key: the agent is asked for fine bins below 50 ft of gap."""
        return bool(self.settings.fine_gap_bins)

    # Task facts that measuring code (settling, evaluation, plots) reads instead of parsing config.
    @property
    def speed_limit_ftps(self) -> float:
        return float(self.settings.speed_limit_ftps)

    @property
    def segment_length_ft(self) -> float:
        return float(self.settings.segment_length_ft)

    @property
    def max_lap_time_s(self) -> float:
        return float(self.settings.max_lap_time_s)

    @property
    def decision_interval_s(self) -> float:
        return 1.0 / self.settings.policy_frequency

    @property
    def accelerations_ftps2(self) -> tuple[float, ...]:
        return ACCELERATIONS_FTPS2

    def lap_completed(self, info: dict) -> bool:
        """Whether the episode that ended with ``info`` finished its lap (``envs.laps``)."""
        return lap_completed(info, self.segment_length_ft)

    def encode_command(self, acceleration_ftps2: float, lane_change: str = "keep") -> int:
        """Action index for (acceleration in ``ACCELERATIONS_FTPS2``, lane change in ``LANE_CHANGES``)."""
        return encode_command(acceleration_ftps2, lane_change, lateral=self.LATERAL)

    def decode_command(self, action) -> tuple[float, str]:
        """(acceleration_ftps2, lane_change) requested by an action index."""
        return decode_command(action, lateral=self.LATERAL)

    def update_metadata(self, video_real_time_ratio: int = 2) -> None:
        """As highway-env, but on this instance (highway-env mutates the class-level dict)."""
        frames_freq = (
            self.settings.simulation_frequency if self._record_video_wrapper else self.settings.policy_frequency
        )
        self.metadata = {**type(self).metadata, "render_fps": video_real_time_ratio * frames_freq}

    # ------------------------------------------------------------------ episode
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """A new lap: robot at 0 ft, 0 ft/s (paper section 3), zombies at their start positions."""
        if options is not None and not isinstance(options, Mapping):
            raise ValueError(f"options must be a dict or None, got {short_repr(options)}")
        unknown = sorted(str(key) for key in (options or {}) if key != "config")
        if unknown:
            raise ValueError(f"options has an unknown key {short_repr(unknown[0])}; the one option is 'config'")
        gym.Env.reset(self, seed=seed, options=options)
        if options and "config" in options:
            self.configure(options["config"])
        elif self.config != self._configured:
            self.configure(None)
        self.update_metadata()
        self.time = 0.0
        self.steps = 0
        self.done = False
        self._lap_over = False
        self.define_spaces()
        self._reset()
        obs = self.observation_type.observe()
        info = self._info(obs)
        if self.lap_traffic is not None:
            info["traffic"] = self.lap_traffic.to_dict()
        if self.render_mode == "human":
            self.render()
        return obs, info

    def close(self) -> None:
        """As highway-env's, and a later ``step()`` raises gymnasium's ClosedEnvironmentError."""
        self._closed = True
        super().close()

    def _check_open(self) -> None:
        if getattr(self, "_closed", False):
            raise ClosedEnvironmentError("the env is closed: make a new one to step")

    def _reset(self) -> None:
        s = self.settings
        road = self._make_road()
        lane_id = self.initial_lane()
        robot = RobotVehicle(
            road,
            road.lanes[lane_id].position(0.0, 0.0),
            0.0,
            0.0,
            ("0", "1", lane_id),
            top_speed=ft_to_m(s.top_speed_ftps),
            speed_limit=ft_to_m(s.speed_limit_ftps),
        )
        road.vehicles.append(robot)
        road.robot = robot
        self.road = road
        self.controlled_vehicles = [robot]
        self._add_zombies(road)
        self._last_terms = dict.fromkeys(REWARD_TERMS, 0.0)
        if s.time_reward:
            self._last_terms["time"] = 0.0

    def _make_road(self) -> SegmentRoad:
        """This lap's road (the straight segment; ``pharos-street-v0`` lays out its street)."""
        s = self.settings
        return SegmentRoad(
            self.lanes_count, ft_to_m(s.segment_length_ft), np_random=self.np_random, record_history=s.show_trajectories
        )

    zombie_class: type[ZombieVehicle] = ZombieVehicle
    """The zombies' driver (``pharos-street-v0``: one that obeys the street's rules)."""

    lap_traffic: LapTraffic | None = None
    """This lap's drawn traffic (``traffic:`` set), None for the fixed ``zombies.*`` traffic."""

    def _add_zombies(self, road: SegmentRoad) -> None:
        if self.settings.traffic is not None:
            self._add_traffic(road)
        else:
            self._add_fixed_zombies(road)

    def _add_traffic(self, road: SegmentRoad) -> None:
        """This lap's random traffic (envs/traffic.py), drawn from ``np_random``; each zombie starts at its
        desired speed, with its own MOBIL politeness and IDM time headway."""
        t = self.settings.traffic
        lap = draw_traffic(t, self.segment_length_ft, self.lanes_count, self.np_random)
        self.lap_traffic = lap
        for lane_id, x_ft, speed_ftps, politeness, headway in zip(
            lap.lanes, lap.positions_ft, lap.desired_speeds_ftps, lap.politeness, lap.time_headway_s
        ):
            zombie = _zombie(road, lane_id, x_ft, speed_ftps, lane_changes=t.lane_changes, cls=self.zombie_class)
            zombie.POLITENESS = politeness  # instance values over IDMVehicle's class constants
            zombie.TIME_WANTED = headway
            road.vehicles.append(zombie)

    def _add_fixed_zombies(self, road: SegmentRoad) -> None:
        """Zombie i starts at first + i * spacing ft in lane (lanes - 1 - i % lanes), i.e. round robin
        from the rightmost lane, at desired_speeds[i % len] ft/s, optionally jittered by np_random."""
        self.lap_traffic = None
        z = self.settings.zombies
        n = self.lanes_count
        speeds = z.desired_speeds_ftps
        for i in range(z.count):
            lane_id = n - 1 - i % n
            x_ft = z.first_position_ft + i * z.spacing_ft
            speed_ftps = speeds[i % len(speeds)]
            if z.position_jitter_ft:
                x_ft += float(self.np_random.uniform(-z.position_jitter_ft, z.position_jitter_ft))
            if z.speed_jitter_ftps:
                speed_ftps += float(self.np_random.uniform(-z.speed_jitter_ftps, z.speed_jitter_ftps))
                speed_ftps = max(speed_ftps, 1.0)
            road.vehicles.append(
                _zombie(road, lane_id, x_ft, speed_ftps, lane_changes=z.lane_changes, cls=self.zombie_class)
            )

    def step(self, action):
        """Filter and execute the command, simulate one decision interval, then compute the reward.

        Raises gymnasium's ``ResetNeeded`` once the lap has ended (terminated or truncated): driving
        on would leave the segment, so a new lap needs ``reset()``.
        """
        self._check_open()
        if self.road is None or self.vehicle is None:
            raise RuntimeError("call reset() before step()")
        if self._lap_over:
            raise ResetNeeded("the lap has ended (terminated or truncated): call reset() before step()")
        s = self.settings
        robot = self.vehicle
        x0 = float(robot.position[0])
        self.action_type.act(action)  # ValueError only for an index outside the action space
        self.time += self._decision_interval_s
        self._simulate(action)
        self._last_terms = delayed_reward_terms(
            (float(robot.position[0]) - x0) * FT_PER_M, robot.time_above_limit, robot.crashed
        )
        if s.time_reward:
            self._last_terms["time"] = self._decision_interval_s
        reward = self.action_type.last_filter.immediate_penalty + weighted_delayed_reward(self._last_terms, s)
        task_terms = self._task_terms()
        if task_terms:  # only pharos-street-v0 has any: the highway tasks' arithmetic is untouched
            self._last_terms.update(task_terms)
            reward += sum(weight * task_terms[name] for name, weight in self._task_weights().items())
        terminated = bool(robot.crashed)
        truncated = not terminated and (
            robot.position[0] * FT_PER_M >= s.segment_length_ft or self.lap_time_s >= s.max_lap_time_s - LAP_TIME_EPS_S
        )
        self._lap_over = terminated or bool(truncated)
        obs = self.observation_type.observe()
        info = self._info(obs, action)
        if self.render_mode == "human":
            self.render()
        return obs, float(reward), terminated, bool(truncated), info

    def _task_terms(self) -> dict[str, float]:
        """The step's delayed reward terms beyond REWARD_TERMS (unweighted); none on the highway tasks."""
        return {}

    def _task_weights(self) -> dict[str, float]:
        """The reward weight of each of ``_task_terms``."""
        return {}

    def _simulate(self, action=None) -> None:
        """highway-env's frame loop; the command was already handed to the robot and persists."""
        frames, dt = self._frames_per_decision, self._frame_dt_s
        if self.viewer is None:  # no frame to render in between: the road may run them in one go
            self.road.run_frames(frames, dt)
            self.steps += frames
        else:
            for frame in range(frames):
                self.road.act()
                self.road.step(dt)
                self.steps += 1
                if frame < frames - 1:
                    self._automatic_rendering()
        self.enable_auto_render = False

    @property
    def lap_time_s(self) -> float:
        return self.steps / self.settings.simulation_frequency

    def _info(self, obs, action=None) -> dict:
        """Plain-Python values only (docs/CONTRACTS.md): they cross the network unchanged."""
        robot = self.vehicle
        last = self.action_type.last_filter
        return {
            "rewards": {k: float(v) for k, v in self._last_terms.items()},
            "filtered": list(last.reasons),
            "immediate_penalty": float(last.immediate_penalty),
            "filter_penalties": {
                "longitudinal": float(last.longitudinal_penalty),
                "lateral": float(last.lateral_penalty),
            },
            "position_ft": float(robot.position[0]) * FT_PER_M,
            "speed_ftps": float(robot.speed) * FT_PER_M,
            "lane": int(robot.lane_index[2]),
            "lap_time_s": float(self.lap_time_s),
            "crashed": bool(robot.crashed),
            "acceleration_ftps2": float(last.acceleration_ftps2),
            "lane_change": str(last.lane_change),
            "speed_limit_ftps": float(self.settings.speed_limit_ftps),
        }

    def get_available_actions(self) -> list[int]:
        """Action indices the command filter would accept unchanged in the current state."""
        return self.action_type.get_available_actions()

    def render(self):
        if self.render_mode is None:  # highway-env asserts self.spec, which a direct construction lacks
            gym.logger.warn('render() called without a render_mode; construct with render_mode="rgb_array"')
            return None
        return super().render()


def _zombie(
    road, lane_id: int, x_ft: float, speed_ftps: float, *, lane_changes: bool, cls: type[ZombieVehicle] = ZombieVehicle
) -> ZombieVehicle:
    """A zombie (of class ``cls``) at ``x_ft`` on lane ``lane_id``, driving (and aiming for) ``speed_ftps``."""
    speed = ft_to_m(speed_ftps)
    return cls(
        road,
        road.lanes[lane_id].position(ft_to_m(x_ft), 0.0),
        0.0,
        speed,
        target_lane_index=("0", "1", lane_id),
        target_speed=speed,
        enable_lane_change=lane_changes,
    )
