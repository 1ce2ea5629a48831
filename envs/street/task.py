"""``pharos-street-v0``: acceleration control on a street with traffic lights, stop and speed signs, bends."""

from __future__ import annotations

import numpy as np

from envs.percepts import PERCEPT_DESCRIPTIONS, PerceptObservation
from envs.pharos_env import PharosEnv
from envs.street.config import StreetConfig
from envs.street.generate import generate_segments
from envs.street.road import LIGHT_CODES, STOP_LINE_CODES, Street, StreetRoad
from envs.street.rules import RobotRules, StreetZombie
from envs.units import FT_PER_M

STREET_TERMS = ("violation", "bend_speed")
"""``info["rewards"]`` terms beyond the highway tasks': violations this step, seconds in a bend too fast."""


class StreetPercepts(PerceptObservation):
    """The Pharos percepts plus the street's (envs.street.config.STREET_PERCEPTS), in ft, ft/s and s.

    Within the sensor range ahead: ``distance_to_stop_line`` (front bumper to the next stop line; the
    range when none), ``stop_line_kind`` (0 none, 1 light, 2 stop sign), ``light_state`` (0 none, 1 green,
    2 yellow, 3 red) and ``light_time`` (s in that state; 0 when none), ``distance_to_bend`` (front
    bumper to the next bend's start; 0 inside one; the range when none), ``bend_advisory_speed`` (that
    bend's; the top speed when none), ``speed_limit`` (here).
    """

    def __init__(self, env, names, sensor_range_ft, top_speed_ftps, lanes_count) -> None:
        base = tuple(n for n in names if n in PERCEPT_DESCRIPTIONS)
        super().__init__(env, base, sensor_range_ft, top_speed_ftps, lanes_count)
        bounds = {
            "distance_to_stop_line": (0.0, sensor_range_ft),
            "stop_line_kind": (0.0, 2.0),
            "light_state": (0.0, 3.0),
            "light_time": (0.0, 600.0),
            "distance_to_bend": (0.0, sensor_range_ft),
            "bend_advisory_speed": (0.0, top_speed_ftps),
            "speed_limit": (0.0, top_speed_ftps),
        }
        self.names = tuple(names)
        low, high = dict(zip(base, self.low)), dict(zip(base, self.high))
        self.low = np.array([low.get(n, bounds.get(n, (0, 0))[0]) for n in names], dtype=np.float32)
        self.high = np.array([high.get(n, bounds.get(n, (0, 0))[1]) for n in names], dtype=np.float32)
        self.top_speed_ftps = float(top_speed_ftps)

    def values(self) -> dict[str, float]:
        values = super().values()
        robot = self.env.vehicle
        street: Street = robot.road.street
        r = self.sensor_range_ft
        x = float(robot.position[0]) * FT_PER_M
        front = x + robot.LENGTH / 2 * FT_PER_M
        line = street.next_stop_line(front)
        in_range = line is not None and line.line_ft - front <= r
        values["distance_to_stop_line"] = line.line_ft - front if in_range else r
        values["stop_line_kind"] = STOP_LINE_CODES[line.kind] if in_range else 0.0
        if in_range and line.kind == "signal":
            state, since = line.light(robot.road.time_s)
            values["light_state"], values["light_time"] = LIGHT_CODES[state], since
        else:
            values["light_state"] = values["light_time"] = 0.0
        bend = street.bend_at_or_ahead(x)
        bend_in_range = bend is not None and bend.start_ft - front <= r
        values["distance_to_bend"] = max(bend.start_ft - front, 0.0) if bend_in_range else r
        values["bend_advisory_speed"] = bend.advisory_ftps if bend_in_range else self.top_speed_ftps
        values["speed_limit"] = street.limit_at(x)
        return values


class PharosStreetEnv(PharosEnv):
    """
    Learn acceleration control on a street: traffic lights, stop signs, speed signs and bends.

    ## Description
    Paper section 2: Pharos models "streets and multi-lane highways, with bends and intersections",
    with "traffic lights, signs and road markings"; section 5 names the scenarios a subsumption
    architecture is for, "intersections without traffic, intersections with traffic and closely-spaced
    intersections". The street is one lane of ``segment_length_ft`` (3500 ft) made of typed segments
    (``road.segments``, envs/street/config.py): ``straight`` (``length_ft``, optional
    ``speed_limit_ftps``), ``bend`` (``radius_ft``, ``angle_deg``, ``direction``; advisory speed
    sqrt(g R (e + f)), AASHTO Green Book eq. 3-8), ``signal`` (a junction ``width_ft`` wide whose
    light runs ``green_s``, ``yellow_s``, ``red_s`` from ``offset_s``; optional ``cross_traffic``),
    ``stop_sign`` and ``speed_sign`` (``speed_limit_ftps`` from here). Or ``road.generate`` samples a
    street from the env's seed on every reset, and ``road.preset`` names one of four generate specs
    (``intersections``, ``closely_spaced``, ``bends``, ``mixed``, the default; envs.street.config.STREET_PRESETS).
    The robot starts at 0 ft and 0 ft/s; the limit at the start is ``speed_limit_ftps`` (44 ft/s, 30 mph).
    Zombies (``traffic``: light, 30..44 ft/s) obey the rules: they stop for red and yellow lights they
    can stop for and at stop signs and slow for bends and lower limits, so queues form
    (envs/street/rules.py). Vehicles move along the street's lane (the Pharos segment's dynamics); the
    street's shape is drawn with highway-env's ``StraightLane`` and ``CircularLane``.

    ## Action Space
    ``Discrete(7)``, as ``pharos-accel-v0``: ``envs.ACCELERATIONS_FTPS2[i]`` ft/s^2 held for 0.5 s.

    ## Observation Space
    ``Box(float32)`` of named percepts (``env.unwrapped.percept_names``): ``speed``, ``gap_ahead``,
    then (``percepts: null``, the default) every street percept the road's features make active:
    ``distance_to_stop_line`` (ft) and ``stop_line_kind`` (0/1 light/2 stop sign) with signals or stop
    signs; ``light_state`` (0 none/1 green/2 yellow/3 red) and ``light_time`` (s in that state) with
    signals; ``distance_to_bend`` (ft, 0 inside) and ``bend_advisory_speed`` (ft/s) with bends;
    ``speed_limit`` (ft/s) with speed signs or straights with their own limit. Each reads its "none"
    value when nothing is within ``sensor_range_ft`` ahead. Naming one the road cannot have is a ValueError.

    ## Rewards
    The ``pharos-accel-v0`` terms (progress, speed_limit against the limit where the robot is,
    collision, time when ``time_reward`` is set) plus, in ``info["rewards"]``: ``violation`` = violations
    this step (front bumper past a red light's stop line, or past a stop sign's line without a stop
    below ``stop_speed_ftps`` within ``stop_zone_ft`` before it), weight ``violation_reward`` (-5), and
    ``bend_speed`` = seconds this step in a bend above its advisory + ``bend_speed_margin_ftps`` (3),
    weight ``bend_speed_reward`` (-2 per s, as the limit). Braking at a standstill is filtered as before.

    ## Starting State
    0 ft, 0 ft/s, lap time 0 (the lights' phases start at their offsets); zombies placed by ``traffic``.

    ## Episode End
    Truncated at the road's end or ``max_lap_time_s``. Terminated on a collision, which includes entering
    a junction with cross traffic on red and driving a bend above its skid speed sqrt(g R (e + mu))
    (``skid_friction`` mu 0.5: the car leaves the road; ``info["left_road"]``).

    ## Information
    The ``pharos-accel-v0`` keys plus ``violations`` (this lap so far), ``violation_events`` (this lap:
    kind, segment index, line), ``left_road``, and ``speed_limit_ftps`` is the limit where the robot is.
    ``reset()``'s info has ``street``: the segments of this lap's street.

    ## Arguments
    ```python
    import gymnasium as gym, envs
    env = gym.make("pharos-street-v0", render_mode="rgb_array", config={"road": {"preset": "closely_spaced"}})
    env = gym.make("pharos-street-v0", config={"road": {"segments": [
        {"type": "straight", "length_ft": 400}, {"type": "signal", "green_s": 15, "red_s": 15},
        {"type": "straight", "length_ft": 300}, {"type": "bend", "radius_ft": 300, "angle_deg": 60}]}})
    ```
    The model is ``envs.street.config.StreetConfig``; docs/environment.md tables every key and every
    segment key with its bounds and source.

    ## Version History
    - v0: Initial version (Icarus issue 13).
    """

    LATERAL = False
    config_model = StreetConfig
    settings: StreetConfig
    zombie_class = StreetZombie
    percept_observation = StreetPercepts
    street: Street | None = None
    rules_class: type[RobotRules] = RobotRules
    """What the robot is judged by (``pharos-street-v1``: no rule-made crash on red)."""

    def _make_road(self) -> StreetRoad:
        s = self.settings
        spec = s.road.generate_spec()
        segments = (
            s.road.fixed_segments()
            if spec is None
            else generate_segments(spec, float(s.segment_length_ft), self.np_random)
        )
        street = Street.build(
            segments,
            float(s.segment_length_ft),
            float(s.speed_limit_ftps),
            superelevation=float(s.superelevation),
            side_friction=float(s.side_friction),
            skid_friction=float(s.skid_friction),
        )
        self.street = street
        road = StreetRoad(street, np_random=self.np_random, record_history=s.show_trajectories)
        road.rules = self.rules_class(street, s)
        return road

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = super().reset(seed=seed, options=options)
        info["street"] = [segment.model_dump() for segment in self.street.segments]
        return obs, info

    def _reset(self) -> None:
        super()._reset()
        self._last_terms.update(dict.fromkeys(STREET_TERMS, 0.0))
        self._violations_before = 0

    def _task_terms(self) -> dict[str, float]:
        rules = self.road.rules
        violations = rules.violations - self._violations_before
        self._violations_before = rules.violations
        bend_s = rules.bend_speed_s
        rules.start_decision()
        return {"violation": float(violations), "bend_speed": float(bend_s)}

    def _task_weights(self) -> dict[str, float]:
        s = self.settings
        return {"violation": float(s.violation_reward), "bend_speed": float(s.bend_speed_reward)}

    _violations_before = 0

    road_kind = "street"
    """A street: Icarus' default bins are its street table (``icarus.default_bins``)."""

    @property
    def speed_limit_ftps(self) -> float:
        """The limit where the robot is (the street's limit changes at speed signs)."""
        if self.road is None or self.street is None:
            return float(self.settings.speed_limit_ftps)
        return float(self.street.limit_at(float(self.vehicle.position[0]) * FT_PER_M))

    def _info(self, obs, action=None) -> dict:
        info = super()._info(obs, action)
        rules = self.road.rules
        info["speed_limit_ftps"] = self.speed_limit_ftps
        info["violations"] = int(rules.violations)
        info["violation_events"] = [dict(e) for e in rules.events if e["kind"] != "left_road"]
        info["left_road"] = bool(rules.left_road)
        return info

    def render(self):
        if self.render_mode is not None and self.viewer is None:
            from envs.street.render import StreetViewer

            self.viewer = StreetViewer(self)
        return super().render()
