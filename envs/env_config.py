"""The Pharos/R env config as typed pydantic models: one per task, each default and bound written once.

``PharosConfig`` holds the keys both tasks share; ``AccelConfig`` (``pharos-accel-v0``) and
``MultilaneConfig`` (``pharos-multilane-v0``) subclass it and override only the defaults that differ
(traffic, percepts) or add keys (lanes), as highway-env layers ``default_config()``. The env keeps
``config`` as highway-env's plain dict (``AbstractEnv`` and its renderer read it) and the validated
model as ``settings``, from which it reads its own keys by name. Units: feet and seconds.

Bounds keep one step short and finite (issue 17): physics frames per decision, vehicles and lap
time are capped, and every number must be finite. Each field's description gives its source:
the paper's section 3, "paper silent, chosen here", or highway-env's own default.
"""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal

from pydantic import Field, StrictBool, StrictStr, model_validator

from envs.percepts import MAX_SPEED_FTPS, MULTILANE_PERCEPTS, SINGLE_LANE_PERCEPTS, check_percept_names
from envs.sensors import ROAD_SENSORS, SENSOR_PERCEPTS
from envs.traffic import CAR_LENGTH_FT, FT_PER_MILE, most_zombies
from icarus_common.errors import ConfigError, Integer, Real, StrictModel, short_repr

MIN_ZOMBIE_START_FT = 20.0
"""Zombies start at least this far from the robot's start (a car is 16.4 ft long)."""

MAX_SEGMENT_FT = 1e6
"""Longest segment (189 miles); zombie positions are bounded by the segment (a check across keys)."""

MAX_FRAMES_PER_DECISION = 1000
"""simulation_frequency / policy_frequency at most: one step simulates at most 1000 physics frames."""

MAX_PAIR_FRAMES_PER_DECISION = 1_000_000
"""Vehicle pairs x physics frames in one step, at most. highway-env's road compares every vehicle
with every other each frame (about 1.7 us a pair on the 2-core dev machine), so this keeps one step
under about 2 s: 1000 zombies at one frame per decision, 631 at the default 5 frames, 62 at 500."""

MAX_LANES = 8

MAX_REWARD_WEIGHT = 1e6
"""Largest magnitude of a reward weight. A step covers at most 131 ft/s x 1000 s = 131,000 ft (and as
many seconds), so a step's reward stays below ~1e11, far inside float32 (SB3's buffers: 3.4e38)
and float64; 1e308 made the reward infinite."""

MIN_SPEED_LIMIT_FTPS = 5 * 5280 / 3600
"""Lowest speed limit: 5 mph (7.33 ft/s), the lowest posted in practice (parking lots, shared streets);
a limit of 1e-300 ft/s was accepted and made every move a violation."""


Number = Real
"""A finite int or float, kept as given (icarus_common.errors.Real), so the config dict reads as the
user wrote it and arithmetic on it is exactly the pre-model code's."""

SpeedFtps = Annotated[Number, Field(gt=0, le=MAX_SPEED_FTPS)]
"""A speed in ft/s up to highway-env's Vehicle.MAX_SPEED (no vehicle drives faster)."""

SpeedLimitFtps = Annotated[Number, Field(ge=MIN_SPEED_LIMIT_FTPS, le=MAX_SPEED_FTPS)]
"""A posted speed limit in ft/s: 5 mph (MIN_SPEED_LIMIT_FTPS) up to highway-env's Vehicle.MAX_SPEED."""


class ZombiesConfig(StrictModel):
    """Zombie traffic: highway-env IDM cars, placed round robin from the rightmost lane, that wrap
    from the end of the segment to its start. Paper silent on all of it (chosen here)."""

    count: Integer = Field(
        0,
        ge=0,
        le=1000,
        description="zombie cars. Paper silent, chosen here; with the robot, at most 1e6 vehicle pairs x "
        "physics frames per step (MAX_PAIR_FRAMES_PER_DECISION: a step stays under ~2 s)",
    )
    first_position_ft: Number = Field(
        400.0,
        ge=MIN_ZOMBIE_START_FT,
        le=MAX_SEGMENT_FT,
        description="start of zombie 0, ft ahead of the robot's start (at least 20 ft: a car is 16.4 ft "
        "long); every zombie must start on the segment. Chosen here",
    )
    spacing_ft: Number = Field(
        1000.0,
        ge=MIN_ZOMBIE_START_FT,
        le=MAX_SEGMENT_FT,
        description="zombie i starts at first + i x spacing ft. Chosen here",
    )
    desired_speeds_ftps: list[SpeedFtps] = Field(
        [80.0],
        min_length=1,
        description="IDM desired speed of zombie i: desired_speeds[i % len] (at most highway-env's "
        "Vehicle.MAX_SPEED). Chosen here",
    )
    lane_changes: StrictBool = Field(False, description="True: zombies change lanes (highway-env's MOBIL). Chosen here")
    position_jitter_ft: Number = Field(
        0.0,
        ge=0,
        le=MAX_SEGMENT_FT,
        description="uniform +- jitter of each start position, drawn from the env's seed; every "
        "jittered zombie must start 20 ft or more ahead and on the segment. Chosen here",
    )
    speed_jitter_ftps: Number = Field(
        0.0,
        ge=0,
        le=MAX_SPEED_FTPS,
        description="uniform +- jitter of each desired speed (the result at least 1 ft/s and at most highway-env's "
        "Vehicle.MAX_SPEED). Chosen here",
    )


class TrafficConfig(StrictModel):
    """Seeded random traffic, drawn on every ``reset()`` from the env's ``np_random`` (envs/traffic.py).

    The number of zombies is ``count`` if given, else a Poisson draw with mean density x lanes x the
    placement region's length in miles (``density_vpmpl``, else the ``preset``'s density), at most
    what fits. Each zombie is then kept with ``presence_probability``; lanes are uniform over the
    lanes that still have room, positions uniform in the region with at least ``min_gap_ft``
    bumper to bumper, and the desired speed, MOBIL politeness and IDM time headway uniform in their
    ranges. Paper silent on all of it: chosen here, each default's source in its description.
    """

    preset: Literal["light", "medium", "heavy"] | None = Field(
        None,
        description="named density (TRAFFIC_PRESETS: 6, 12, 20 vehicles/mile/lane, the middles of the Highway "
        "Capacity Manual's levels of service A, B, C); used when count and density_vpmpl are null",
    )
    count: Integer | None = Field(
        None,
        ge=0,
        le=1000,
        description="exact zombies per lap (before presence_probability); beats density_vpmpl and preset. "
        "At most what fits in the lanes at min_gap_ft",
    )
    density_vpmpl: Number | None = Field(
        None,
        gt=0,
        le=FT_PER_MILE / (1 + CAR_LENGTH_FT),
        description="mean vehicles per mile per lane (a Poisson count per lap); beats preset. At most the jam "
        "density 5280 / (min_gap_ft + 16.4 ft car)",
    )
    presence_probability: Number = Field(
        1.0, ge=0, le=1, description="each drawn zombie is kept with this probability. Chosen here"
    )
    first_position_ft: Number = Field(
        100.0,
        ge=MIN_ZOMBIE_START_FT,
        le=MAX_SEGMENT_FT,
        description="placement region start, ft ahead of the robot's start (at least 20 ft). Chosen here",
    )
    last_position_ft: Number | None = Field(
        None,
        ge=MIN_ZOMBIE_START_FT,
        le=MAX_SEGMENT_FT,
        description="placement region end (a zombie's centre); null: the segment's end minus a car length. Chosen here",
    )
    min_gap_ft: Number = Field(
        100.0,
        ge=1,
        le=10000,
        description="least bumper-to-bumper gap at placement: about IDM's desired gap at 45 ft/s (highway-env's "
        "DISTANCE_WANTED 10 m + TIME_WANTED 1.5 s x 13.7 m/s = 30.6 m = 100 ft). Chosen here",
    )
    desired_speed_ftps: list[SpeedFtps] = Field(
        [35.0, 60.0],
        min_length=2,
        max_length=2,
        description="[low, high] of the uniform IDM desired speed (also the start speed); below the 66 ft/s "
        "limit by default, so passing pays. Chosen here",
    )
    politeness: list[Annotated[Number, Field(ge=0, le=1)]] = Field(
        [0.0, 0.0],
        min_length=2,
        max_length=2,
        description="[low, high] of the uniform MOBIL politeness (only with lane_changes). highway-env's "
        "IDMVehicle.POLITENESS: 0",
    )
    time_headway_s: list[Annotated[Number, Field(gt=0, le=10)]] = Field(
        [1.5, 1.5],
        min_length=2,
        max_length=2,
        description="[low, high] of the uniform IDM time headway. highway-env's IDMVehicle.TIME_WANTED: 1.5 s",
    )
    lane_changes: StrictBool = Field(False, description="True: zombies change lanes (highway-env's MOBIL). Chosen here")

    @model_validator(mode="after")
    def _ranges(self) -> TrafficConfig:
        for key in ("desired_speed_ftps", "politeness", "time_headway_s"):
            low, high = getattr(self, key)
            if low > high:
                raise ConfigError(key=key, message=f"must be [low, high] with low <= high, got [{low}, {high}]")
        return self


class FilterConfig(StrictModel):
    """The command filter's options beyond the paper's inappropriate-request checks (envs/command_filter.py)."""

    shield: StrictBool = Field(
        False,
        description="refuse an acceleration after which a rear-end collision (the leader holding its speed, the "
        "robot then braking at -20 ft/s^2) or a red-light violation can no longer be avoided; the nearest safe "
        "acceleration runs, with longitudinal_filter_reward and a reason in info['filtered']. Paper section 2 "
        '("If the effect of such command would be catastrophic, then it must be filtered out"); off: the '
        "released tasks",
    )
    shield_leader_braking_ftps2: Number = Field(
        0.0,
        ge=0,
        le=100,
        description="0: the shield takes the leader to hold its speed (the rule above); > 0: also that it may brake "
        "to a stop at this rate (RSS's longitudinal rule, Shalev-Shwartz et al. 2017; highway-env's zombies brake "
        "at up to IDMVehicle.ACC_MAX, 6 m/s^2 = 19.7 ft/s^2). Chosen here",
    )
    shield_stop_signs: StrictBool = Field(
        False,
        description="with shield: true, also refuse on the streets an acceleration after which the front can no "
        "longer stop before a stop sign's line at -20 ft/s^2 while its stop is not recorded (stop_sign_unavoidable), "
        "and, once stopped, one that moves the front over the line or leaves no stop before it while the cross gap "
        "is not enough (cross_gap_unsafe; CrossTraffic.gap_enough, the zombies' and the expert's test). The "
        "shield's rule (paper section 2) applied to envs/street/rules.py's stop signs, chosen here; off: results "
        "made with shield: true stay as they were",
    )

    @model_validator(mode="after")
    def _stop_signs_need_the_shield(self) -> FilterConfig:
        if self.shield_stop_signs and not self.shield:
            raise ConfigError(key="shield_stop_signs", message="needs 'filter.shield: true'")
        return self


class PharosConfig(StrictModel):
    """The keys both Pharos/R tasks share (the base env's defaults: no traffic)."""

    ALLOWED_PERCEPTS: ClassVar[tuple[str, ...]] = SINGLE_LANE_PERCEPTS

    simulation_frequency: Integer = Field(
        10,
        ge=1,
        le=1000,
        description="[Hz] physics frames per second. Paper silent, chosen here (highway-env's default: 15); "
        "at most 1000 (a step simulates at most 1000 frames)",
    )
    policy_frequency: Number = Field(
        2,
        ge=0.001,
        le=1000,
        description="[Hz] decisions per second: a command holds 1 / policy_frequency s (0.5 s: fine enough for "
        "5 ft/s^2 steps, ~100 decisions per lap). Paper silent, chosen here. It must divide "
        "simulation_frequency, at most 1000 frames per decision (so >= 0.001 Hz)",
    )
    segment_length_ft: Number = Field(
        3500.0,
        ge=100,
        le=MAX_SEGMENT_FT,
        description="length of the road segment; a lap ends at its end. Paper section 3: 3500 ft; at most "
        "1e6 ft, more than a lap can cover (3600 s at 131 ft/s is 472,000 ft)",
    )
    speed_limit_ftps: SpeedLimitFtps = Field(66.0, description="the speed limit. Paper section 3: 66 ft/s")
    top_speed_ftps: Number = Field(
        120.0,
        gt=0,
        le=MAX_SPEED_FTPS,
        description="the robot's physical top speed, above the limit so it can break it. Paper silent, chosen here",
    )
    max_lap_time_s: Number = Field(
        300.0,
        gt=0,
        le=3600,
        description="a lap is truncated at this lap time (a lap at the limit takes ~56 s; at most an hour, "
        "enough for a lap at 1 ft/s). Paper silent, chosen here",
    )
    sensor_range_ft: Number = Field(
        500.0,
        gt=0,
        le=1e5,
        description="how far the robot sees ahead and behind; a gap reads this when no car is within range. "
        "Paper silent, chosen here",
    )
    percepts: list[StrictStr] = Field(
        ["speed", "gap_ahead"],
        description="observation components, in order; the first two always speed, gap_ahead. "
        "Paper section 3: the robot's speed and the distance to the next car",
    )
    zombies: ZombiesConfig = Field(ZombiesConfig(), description="traffic (see the zombies.* keys)")
    traffic: TrafficConfig | None = Field(
        None,
        description="seeded random traffic drawn on every reset (the traffic.* keys); null: the fixed zombies.* "
        "traffic (the v0 tasks)",
    )
    filter: FilterConfig = Field(FilterConfig(), description="command filter options (the filter.* keys)")
    progress_reward: Number = Field(
        0.01,
        ge=0,
        le=MAX_REWARD_WEIGHT,
        description="reward per ft advanced. Paper silent, chosen here (docs/environment.md: why)",
    )
    speed_limit_reward: Number = Field(
        -2.0, ge=-MAX_REWARD_WEIGHT, le=0, description="reward per second above the limit. Paper silent, chosen here"
    )
    collision_reward: Number = Field(
        -10.0, ge=-MAX_REWARD_WEIGHT, le=0, description="reward for a collision. Paper silent, chosen here"
    )
    time_reward: Number = Field(
        0.0,
        ge=-MAX_REWARD_WEIGHT,
        le=0,
        description="reward per second of lap time, so a faster clean lap has a higher return (v1 tasks: -0.02; "
        "docs/environment.md: why). 0 on v0: its results were made without it",
    )
    longitudinal_filter_reward: Number = Field(
        -1.0,
        ge=-MAX_REWARD_WEIGHT,
        le=0,
        description="immediate reward of a filtered acceleration (braking at a standstill). "
        "Paper section 2 (computed in the command filter); value chosen here",
    )
    fine_gap_bins: StrictBool = Field(
        False,
        description="Icarus' default bins fine below 50 ft of gap (5-10 ft) and in closing speed (5, 10, 20 ft/s); "
        "false on every released id (their results were made with the coarse bins). Chosen here",
    )
    lateral_filter_reward: Number = Field(
        -1.0,
        ge=-MAX_REWARD_WEIGHT,
        le=0,
        description="immediate reward of a filtered lane change (multi-lane only); value chosen here",
    )
    screen_width: Integer = Field(
        600,
        ge=1,
        le=4096,
        description="[px] rendered frame width. highway-env's default; at most 4096 (a 4096 x 4096 frame "
        "is 48 MiB, and a recorded step renders one per physics frame)",
    )
    screen_height: Integer = Field(
        150, ge=1, le=4096, description="[px] rendered frame height. highway-env's default; at most 4096, as the width"
    )
    centering_position: list[Annotated[Number, Field(ge=0, le=1)]] = Field(
        [0.3, 0.5],
        min_length=2,
        max_length=2,
        description="where the robot is drawn, as fractions of the frame. highway-env's default",
    )
    scaling: Number = Field(
        5.5,
        ge=0.1,
        le=100,
        description="[px/m] rendering zoom. highway-env's default; 0.1..100 keeps drawing one frame finite "
        "(lane stripes per frame grow as 1 / scaling, a car's sprite as scaling)",
    )
    show_trajectories: StrictBool = Field(False, description="draw the vehicles' past positions. highway-env's default")
    render_agent: StrictBool = Field(True, description="draw the robot. highway-env's default")
    offscreen_rendering: StrictBool | None = Field(
        None, description="None: offscreen unless render_mode is 'human'. highway-env's default"
    )
    real_time_rendering: StrictBool = Field(
        False, description="'human' rendering at wall-clock speed. highway-env's default"
    )

    def percept_names(self) -> tuple[str, ...]:
        """The observation's components, in order."""
        return tuple(self.percepts)

    @model_validator(mode="after")
    def _consistent(self) -> PharosConfig:
        """Checks across keys, each message naming the key to change."""
        frames = self.simulation_frequency / self.policy_frequency
        if abs(frames - round(frames)) > 1e-9 or round(frames) < 1:
            raise ConfigError(
                key="policy_frequency",
                message=f"({self.policy_frequency}) must divide "
                f"'simulation_frequency' ({self.simulation_frequency}) a whole number of times",
            )
        frames = round(frames)
        if frames > MAX_FRAMES_PER_DECISION:
            raise ConfigError(
                key="policy_frequency",
                message=f"({self.policy_frequency}) gives {frames} physics frames per "
                f"decision at 'simulation_frequency' ({self.simulation_frequency}); at most "
                f"{MAX_FRAMES_PER_DECISION} keep one step short",
            )
        if self.top_speed_ftps <= self.speed_limit_ftps:
            raise ConfigError(
                key="top_speed_ftps",
                message=f"({self.top_speed_ftps}) must be above "
                f"'speed_limit_ftps' ({self.speed_limit_ftps}): the robot can break the limit",
            )
        if self.percepts is not None:  # None: the task derives them (pharos-street-v0, from its road)
            check_percept_names(self.percepts, self.ALLOWED_PERCEPTS)
        z = self.zombies
        if self.traffic is not None and z.count:
            raise ConfigError(
                key="zombies.count",
                message=f"({z.count}) must be 0 when 'traffic' is set: the traffic section "
                "places the zombies (set traffic to null for the fixed zombies.* traffic)",
            )
        vehicles, vehicles_key = self.most_vehicles()
        if z.count:
            if z.first_position_ft - z.position_jitter_ft < MIN_ZOMBIE_START_FT:
                raise ConfigError(
                    key="zombies.position_jitter_ft",
                    message=f"({z.position_jitter_ft}) could put the "
                    f"first zombie closer than {MIN_ZOMBIE_START_FT:g} ft to the robot's start",
                )
            last = z.first_position_ft + (z.count - 1) * z.spacing_ft + z.position_jitter_ft
            if last >= self.segment_length_ft:
                raise ConfigError(
                    key="zombies.spacing_ft",
                    message=f"{z.count} zombies from "
                    f"{z.first_position_ft:g} ft every {z.spacing_ft:g} ft reach {last:g} ft, "
                    f"beyond the {self.segment_length_ft:g} ft segment",
                )
        frames, per = self.frames_per_step()
        pair_frames = vehicles * (vehicles - 1) // 2 * frames
        up_to = "" if self.traffic is None else "up to "
        if pair_frames > MAX_PAIR_FRAMES_PER_DECISION:
            raise ConfigError(
                key=vehicles_key,
                message=f"{up_to}{vehicles - 1} zombies at {frames} physics frames per {per} "
                f"make {pair_frames:,} vehicle-pair updates per step, more than {MAX_PAIR_FRAMES_PER_DECISION:,} "
                "(about 2 s); use fewer zombies or fewer frames per decision",
            )
        return self

    def most_vehicles(self) -> tuple[int, str]:
        """The most vehicles on the road in a lap (robot included), and the key that sets the number."""
        if self.traffic is None:
            return self.zombies.count + 1, "zombies.count"
        lanes = getattr(self, "lanes_count", 1)
        key = "traffic.count" if self.traffic.count is not None else "traffic.density_vpmpl"
        return most_zombies(self.traffic, self.segment_length_ft, lanes) + 1, key

    def frames_per_step(self) -> tuple[int, str]:
        """The most physics frames one step simulates, and what takes them: a decision, or (active
        perception) a request's ``request_time_s`` when that is longer."""
        frames = round(self.simulation_frequency / self.policy_frequency)
        active = getattr(self, "active_perception", None)
        request = 0 if active is None else round(active.request_time_s * self.simulation_frequency)
        if request > frames:
            return request, "request (active_perception.request_time_s)"
        return frames, "decision"


class AccelConfig(PharosConfig):
    """``pharos-accel-v0``: one lane, traffic faster than the limit."""

    zombies: ZombiesConfig = Field(
        ZombiesConfig(count=2, desired_speeds_ftps=[80.0, 90.0]),
        description="two zombies faster than the limit, so the limit is always reachable (paper's Figure 4)",
    )


class MultilaneConfig(PharosConfig):
    """``pharos-multilane-v0``: lanes, lane-change percepts, slower traffic in every lane."""

    ALLOWED_PERCEPTS: ClassVar[tuple[str, ...]] = MULTILANE_PERCEPTS

    percepts: list[StrictStr] = Field(
        [
            "speed",
            "gap_ahead",
            "lane_index",
            "gap_ahead_left",
            "gap_behind_left",
            "gap_ahead_right",
            "gap_behind_right",
            "lane_change_active",
        ],
        description="observation components; the first two always speed, gap_ahead (paper section 3), "
        "then the lane and the adjacent lanes' gaps (chosen here)",
    )
    zombies: ZombiesConfig = Field(
        ZombiesConfig(count=6, first_position_ft=300.0, spacing_ft=300.0, desired_speeds_ftps=[40.0, 50.0]),
        description="six zombies slower than the limit, two per lane: passing pays",
    )
    lanes_count: Integer = Field(
        3, ge=1, le=MAX_LANES, description="parallel lanes, 0 = leftmost. Paper silent, chosen here"
    )
    initial_lane: Integer | None = Field(
        None,
        ge=0,
        le=MAX_LANES - 1,
        description="the robot's start lane, below lanes_count; None: the rightmost. Chosen here",
    )

    @model_validator(mode="after")
    def _lane_exists(self) -> MultilaneConfig:
        lane = self.initial_lane
        if lane is not None and lane >= self.lanes_count:
            raise ConfigError(
                key="initial_lane", message=f"({short_repr(lane)}) must be below lanes_count ({self.lanes_count})"
            )
        return self


V1_TIME_REWARD = -0.02
"""The v1 tasks' ``time_reward`` per second. Every clean lap earns the same progress (0.01 x 3500 ft =
35), so without it a 65 s lap and an 89 s lap return the same; with it the return is 35 - 0.02 x lap
time, strictly higher for a faster lap. -0.02 is small enough that a lap truncated at 300 s with no
progress (-6) still returns more than a collision (-10), so ending a lap by crashing never pays
more than standing still, and a collision at the start is worse than the slowest clean lap (29)."""


class AccelV1Config(AccelConfig):
    """``pharos-accel-v1``: the paper's task with a random leader in half of the laps and a time term."""

    zombies: ZombiesConfig = Field(ZombiesConfig(), description="no fixed zombies: the traffic section places them")
    traffic: TrafficConfig | None = Field(
        TrafficConfig(
            count=1,
            presence_probability=0.5,
            first_position_ft=200.0,
            last_position_ft=1500.0,
            desired_speed_ftps=[30.0, 60.0],
        ),
        description="v1: in half of the laps one leader, placed uniformly 200..1500 ft ahead, at a desired "
        "speed uniform in 30..60 ft/s (below the limit: car following matters); the other half an empty road",
    )
    time_reward: Number = Field(
        V1_TIME_REWARD, ge=-MAX_REWARD_WEIGHT, le=0, description="reward per second of lap time (V1_TIME_REWARD)"
    )


class MultilaneV1Config(MultilaneConfig):
    """``pharos-multilane-v1``: the multi-lane task with seeded random traffic and a time term."""

    zombies: ZombiesConfig = Field(ZombiesConfig(), description="no fixed zombies: the traffic section places them")
    traffic: TrafficConfig | None = Field(
        TrafficConfig(preset="light"),
        description="v1: light traffic (6 vehicles/mile/lane, a Poisson count: about 12 zombies on 3 lanes of "
        "3500 ft, twice v0's six), desired speeds uniform in 35..60 ft/s",
    )
    time_reward: Number = Field(
        V1_TIME_REWARD, ge=-MAX_REWARD_WEIGHT, le=0, description="reward per second of lap time (V1_TIME_REWARD)"
    )


class ActivePerceptionConfig(StrictModel):
    """The perceptual subcycle of ``pharos-multilane-active-v0`` (paper section 5, after Whitehead and
    Ballard 1991): which sensors can be requested, how many requests a decision may make, what one costs."""

    sensors: list[StrictStr] = Field(
        list(ROAD_SENSORS),
        min_length=1,
        description="sensors the agent may request, one action each (envs.sensors.SENSOR_PERCEPTS); next_light "
        "and next_bend read 'none' on a highway. Default: the five lane sensors, which between them return the "
        "passive multi-lane task's percepts (plus closing_speed)",
    )
    max_requests: Integer = Field(
        3,
        ge=0,
        le=32,
        description="requests per decision at most; one more is filtered (excess_request_reward) and the "
        "robot holds its speed and lane for the decision. 3: chosen here (Whitehead and Ballard's agent looks "
        "a few times per overt action); 0 makes every request excess",
    )
    request_reward: Number = Field(
        -0.01,
        ge=-MAX_REWARD_WEIGHT,
        le=0,
        description="reward of each accepted request (its cost). -0.01: chosen here, the time term of half a "
        "decision (V1_TIME_REWARD x 0.5 s), small beside a decision's progress (~0.3)",
    )
    request_time_s: Number = Field(
        0.0,
        ge=0,
        le=10,
        description="simulated seconds each accepted request takes (the traffic moves on meanwhile); a multiple "
        "of 1 / simulation_frequency. 0: chosen here, requests are instantaneous (Pharos answers between frames)",
    )
    excess_request_reward: Number = Field(
        -1.0,
        ge=-MAX_REWARD_WEIGHT,
        le=0,
        description="immediate penalty of a request beyond max_requests (filtered, as a command is). -1: as "
        "lateral_filter_reward's default",
    )

    SENSORS: ClassVar[dict[str, tuple[str, ...]]] = SENSOR_PERCEPTS
    """The sensor names this task's ``sensors`` may list (``envs.sensors``)."""

    @model_validator(mode="after")
    def _known_sensors(self) -> ActivePerceptionConfig:
        sensors = self.sensors or []  # None: the task's default (pharos-street-active-v0)
        for name in sensors:
            if name not in self.SENSORS:
                raise ConfigError(
                    key="sensors", message=f"has an unknown sensor {short_repr(name)}; choose from {list(self.SENSORS)}"
                )
        if len(set(sensors)) != len(sensors):
            raise ConfigError(key="sensors", message=f"lists a sensor twice: {short_repr(sensors)}")
        return self


def check_active_task(config: PharosConfig, env_id: str, passive_percepts: object) -> None:
    """What an active-perception task's config must satisfy beyond its sections: ``percepts`` at the
    passive task's default (the sensors decide the observation) and ``request_time_s`` whole frames."""
    if config.percepts != passive_percepts:
        raise ConfigError(
            key="percepts",
            message=f"is not used by {env_id} (its observation is the readings "
            "of this decision's requests): choose sensors with active_perception.sensors",
        )
    frames = config.active_perception.request_time_s * config.simulation_frequency
    if abs(frames - round(frames)) > 1e-9:
        raise ConfigError(
            key="active_perception.request_time_s",
            message=f"({config.active_perception.request_time_s}) must be a "
            f"whole number of physics frames (multiples of 1/{config.simulation_frequency} s)",
        )


class MultilaneActiveConfig(MultilaneV1Config):
    """``pharos-multilane-active-v0``: pharos-multilane-v1 with perceptual requests as actions."""

    active_perception: ActivePerceptionConfig = Field(
        ActivePerceptionConfig(), description="the perceptual subcycle (the active_perception.* rows)"
    )

    @model_validator(mode="after")
    def _percepts_unused(self) -> MultilaneActiveConfig:
        check_active_task(self, "pharos-multilane-active-v0", MultilaneConfig.model_fields["percepts"].default)
        return self
