"""``pharos-street-v0``'s config: the road's segments (typed, unit-suffixed keys), generation, presets.

A street is a list of segments laid end to end from 0 ft along one lane; after the last segment the
road runs straight to ``segment_length_ft``. ``road`` holds ``segments`` (a list; beats the others),
``generate`` (beats ``preset``) (sampled from the env's seed on every reset, envs/street/generate.py) or ``preset``
(a named ``generate`` spec, ``STREET_PRESETS``). Every segment is checked here, before any reset,
so a road that cannot be built is a one-line ValueError naming the segment (counting from 0) and
its key: ``road.segments.1.radius_ft must be in [30, 100000], got 5``.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, ClassVar, Literal

from pydantic import Field, PrivateAttr, StrictStr, ValidationError, field_validator, model_validator

from envs.env_config import (
    MAX_REWARD_WEIGHT,
    MIN_SPEED_LIMIT_FTPS,
    V1_TIME_REWARD,
    ActivePerceptionConfig,
    Integer,
    Number,
    PharosConfig,
    SpeedLimitFtps,
    TrafficConfig,
    check_active_task,
)
from envs.percepts import SINGLE_LANE_PERCEPTS, check_percept_names
from envs.sensors import STREET_ROAD_SENSORS, STREET_SENSOR_PERCEPTS
from icarus_common.errors import ConfigError, StrictModel, config_error, short_repr

MIN_BEND_RADIUS_FT = 30.0
"""Smallest bend radius: AASHTO's minimum design radius for a 15 mph turning roadway (Green Book 2018,
table 3-16: about 50 ft; 30 ft here admits a tight city corner); far below it the lane (12 ft)
would overlap itself on the drawing."""

MIN_STRAIGHT_FT = 1.0
"""Shortest straight: one foot, well under a car (16.4 ft) and far above float noise (1e-300 ft made
the drawing divide by zero, and two junctions 1e-12 ft apart passed the overlap check)."""

MIN_JUNCTION_WIDTH_FT = 10.0
"""Narrowest junction: one 10 ft lane (AASHTO's narrowest travel lane) crossing the street."""

MAX_BLOCKS = 1000
"""Most blocks of a generated street: a lap lasts at most an hour (max_lap_time_s <= 3600), which
at the 44 ft/s urban limit is 158,400 ft, 600 of Manhattan's 264 ft blocks. A billion blocks took
minutes and gigabytes per reset."""

MAX_SEGMENTS = 2 * MAX_BLOCKS + 1
"""Most segments of a fixed street: as many as the largest generated one (a straight and a block,
MAX_BLOCKS times, and the last straight)."""

MAX_RULE_CHECKS_PER_STEP = 5_000_000
"""Vehicles x physics frames x (1 + the street's limit changes, stop lines and bends) in one step, at
most (a request's frames count when longer than a decision's). Each frame every vehicle checks the
limits and bends within its lookahead and the robot the stop lines near it: the worst street this
allows (44 zombies at 1000 frames per decision behind 110 speed signs 1 ft apart) steps in about
0.4 s on the 2-core dev machine; 12,000 such signs took 6.8 s a step before it."""

MAX_BLOCK_WEIGHT = 1e6
"""Largest relative weight of a block type: a 1e6 : 1 ratio already makes a type all but never drawn,
and four weights sum without overflow (two of 1e308 made the sum infinite)."""

JUNCTION_WIDTH_FT = 40.0
"""Default width of an intersection crossed by the street: two 12 ft cross lanes plus two 8 ft
parking/shoulder strips (chosen here; AASHTO lane widths 10-12 ft)."""


class _Segment(StrictModel):
    kind: ClassVar[str]

    @property
    def length_along_ft(self) -> float:
        """How far the segment runs along the street."""
        return 0.0


class StraightSegment(_Segment):
    """A straight stretch, optionally with its own speed limit from its start."""

    kind: ClassVar[str] = "straight"
    type: Literal["straight"] = "straight"
    length_ft: Number = Field(
        ge=MIN_STRAIGHT_FT, le=1e5, description="length of the stretch (required); at least MIN_STRAIGHT_FT"
    )
    speed_limit_ftps: SpeedLimitFtps | None = Field(
        None, description="speed limit from the stretch's start; null: the limit so far"
    )

    @property
    def length_along_ft(self) -> float:
        return float(self.length_ft)


class BendSegment(_Segment):
    """A circular arc; its advisory speed is sqrt(g R (e + f)) (AASHTO Green Book eq. 3-8)."""

    kind: ClassVar[str] = "bend"
    type: Literal["bend"] = "bend"
    radius_ft: Number = Field(ge=MIN_BEND_RADIUS_FT, le=1e5, description="radius of the lane's centre line (required)")
    angle_deg: Number = Field(gt=0, le=180, description="how far the street turns (required); at most a U-turn")
    direction: Literal["left", "right"] = Field("left", description="which way the street turns")

    @property
    def length_along_ft(self) -> float:
        return float(self.radius_ft) * math.radians(float(self.angle_deg))


class SignalSegment(_Segment):
    """An intersection with a traffic light; the stop line is at the segment's start."""

    kind: ClassVar[str] = "signal"
    type: Literal["signal"] = "signal"
    green_s: Number = Field(20.0, gt=0, le=600, description="green time. Chosen here (a short urban cycle)")
    yellow_s: Number = Field(
        4.0,
        gt=0,
        le=60,
        description="yellow time; ITE's change interval 1 s + v / (2 x 10 ft/s^2) is 3.2 s at 44 ft/s, "
        "4 s is the common practice up to 35 mph",
    )
    red_s: Number = Field(20.0, gt=0, le=600, description="red time. Chosen here (the cross street's green)")
    offset_s: Number = Field(0.0, ge=0, le=1800, description="phase offset: at lap time t the cycle is at t + offset_s")
    width_ft: Number = Field(
        JUNCTION_WIDTH_FT, ge=MIN_JUNCTION_WIDTH_FT, le=200, description="junction width along the street"
    )
    cross_traffic: bool = Field(
        False,
        description="true: cross traffic occupies the junction while the cross direction has green (our red); "
        "entering it then is a collision",
    )

    @property
    def length_along_ft(self) -> float:
        return float(self.width_ft)


class StopSignSegment(_Segment):
    """An intersection with a stop sign: stop (below ``stop_speed_ftps`` of the street) within
    ``stop_zone_ft`` before the line, then go."""

    kind: ClassVar[str] = "stop_sign"
    type: Literal["stop_sign"] = "stop_sign"
    width_ft: Number = Field(
        JUNCTION_WIDTH_FT, ge=MIN_JUNCTION_WIDTH_FT, le=200, description="junction width along the street"
    )

    @property
    def length_along_ft(self) -> float:
        return float(self.width_ft)


class SpeedSignSegment(_Segment):
    """A speed-limit sign: the limit changes here (no length along the street)."""

    kind: ClassVar[str] = "speed_sign"
    type: Literal["speed_sign"] = "speed_sign"
    speed_limit_ftps: SpeedLimitFtps = Field(description="the new speed limit (required)")


SEGMENT_TYPES: dict[str, type[_Segment]] = {
    m.kind: m for m in (StraightSegment, BendSegment, SignalSegment, StopSignSegment, SpeedSignSegment)
}
Segment = Annotated[
    StraightSegment | BendSegment | SignalSegment | StopSignSegment | SpeedSignSegment, Field(discriminator="type")
]
"""One ``road.segments`` item: the union of the segment models, told apart by ``type``."""


def parse_segment(index: int, raw: object) -> _Segment:
    """One segment dict as its model, or a one-line ValueError naming ``segment index`` and the key."""
    if isinstance(raw, _Segment):
        return raw
    if not isinstance(raw, dict):
        raise ConfigError(f"must be a mapping with a 'type' key, got {short_repr(raw)}", key=str(index))
    kind = raw.get("type")
    model = SEGMENT_TYPES.get(kind) if isinstance(kind, str) else None
    if model is None:
        raise ConfigError(f"must be one of {list(SEGMENT_TYPES)}, got {short_repr(kind)}", key=f"{index}.type")
    try:
        return model.model_validate(raw)
    except ValidationError as error:
        raise config_error(error, model, prefix=str(index)) from None


def check_layout(segments: list[_Segment], road_length_ft: float | None = None, *, where: str = "") -> None:
    """Checks across segments: an intersection must not overlap another (two stop lines in one
    junction), and the road must fit in ``road_length_ft`` (no stop line beyond the road's end).
    ``where``: the key path of the segments list in the error's key (``road.segments.``)."""
    at = 0.0
    previous_junction = None
    for i, segment in enumerate(segments):
        if segment.kind in ("signal", "stop_sign"):
            if previous_junction is not None and previous_junction[1] == at:
                if {segment.kind, previous_junction[2]} == {"signal", "stop_sign"}:
                    raise ConfigError(
                        f"({segment.kind}) shares the junction of segment {previous_junction[0]} "
                        f"({previous_junction[2]}); a junction has one control",
                        key=f"{where}{i}",
                    )
                raise ConfigError(
                    f"({segment.kind}) overlaps the junction of segment {previous_junction[0]} (two intersections "
                    "need a straight or bend between them)",
                    key=f"{where}{i}",
                )
            previous_junction = (i, at + segment.length_along_ft, segment.kind)
        at += segment.length_along_ft
        if road_length_ft is not None and at > road_length_ft:
            raise ConfigError(
                f"({road_length_ft:g}) is shorter than the road: segment {i} ({segment.kind}) reaches {at:g} ft",
                key="segment_length_ft",
            )


_EXAMPLE_SEGMENTS = {
    "straight": {"type": "straight", "length_ft": 100.0},
    "bend": {"type": "bend", "radius_ft": 100.0, "angle_deg": 10.0},
    "signal": {"type": "signal"},
    "speed_sign": {"type": "speed_sign", "speed_limit_ftps": 30.0},
}
"""A valid segment of each generated kind, to check a generate range's ends with the segment's own bounds."""

Range = Annotated[list[Number], Field(min_length=2, max_length=2)]


class GenerateConfig(StrictModel):
    """How a street is sampled from the env's seed on every reset (envs/street/generate.py).

    Blocks are drawn one after another with ``probabilities`` (straight, bend, signal, stop_sign,
    speed_sign; a straight of ``straight_length_ft`` always separates two blocks) until the next
    would pass ``segment_length_ft``; each block's numbers are uniform in their [low, high] ranges.
    """

    probabilities: dict[
        Literal["bend", "signal", "stop_sign", "speed_sign"], Annotated[Number, Field(ge=0, le=MAX_BLOCK_WEIGHT)]
    ] = Field(
        {"bend": 0.25, "signal": 0.5, "stop_sign": 0.25},
        description="relative weights of the block types between straights (normalised). Chosen here",
    )
    blocks: list[Annotated[Integer, Field(ge=0, le=MAX_BLOCKS)]] = Field(
        [3, 6],
        min_length=2,
        max_length=2,
        description="[low, high] number of blocks (uniform integer), at most MAX_BLOCKS. Chosen here",
    )
    straight_length_ft: Range = Field(
        [300.0, 600.0], description="[low, high] of each straight between blocks. Chosen here (city blocks)"
    )
    bend_radius_ft: Range = Field([150.0, 600.0], description="[low, high] bend radius. Chosen here")
    bend_angle_deg: Range = Field([30.0, 90.0], description="[low, high] bend angle. Chosen here")
    green_s: Range = Field([10.0, 25.0], description="[low, high] green time. Chosen here")
    red_s: Range = Field([10.0, 25.0], description="[low, high] red time. Chosen here")
    yellow_s: Range = Field([4.0, 4.0], description="[low, high] yellow time (SignalSegment.yellow_s)")
    speed_limit_ftps: Range = Field(
        [30.0, 44.0], description="[low, high] of a speed sign's new limit (20-30 mph). Chosen here"
    )
    cross_traffic: bool = Field(True, description="signals get cross traffic (SignalSegment.cross_traffic)")
    max_tries: Integer = Field(
        100, ge=1, le=10000, description="draws before giving up on a street that fits. Chosen here"
    )

    @field_validator(
        "straight_length_ft",
        "bend_radius_ft",
        "bend_angle_deg",
        "green_s",
        "red_s",
        "yellow_s",
        "speed_limit_ftps",
        "blocks",
    )
    @classmethod
    def _ordered(cls, value: list, info) -> list:
        low, high = value
        if low > high:
            raise ValueError(f"must be [low, high] with low <= high, got {value}")
        return value

    @model_validator(mode="after")
    def _possible(self) -> GenerateConfig:
        checks = {
            "straight_length_ft": (StraightSegment, "length_ft"),
            "bend_radius_ft": (BendSegment, "radius_ft"),
            "bend_angle_deg": (BendSegment, "angle_deg"),
            "green_s": (SignalSegment, "green_s"),
            "red_s": (SignalSegment, "red_s"),
            "yellow_s": (SignalSegment, "yellow_s"),
            "speed_limit_ftps": (SpeedSignSegment, "speed_limit_ftps"),
        }
        for key, (model, field) in checks.items():
            for value in getattr(self, key):
                try:
                    parse_segment(0, {**_EXAMPLE_SEGMENTS[model.kind], field: value})
                except ConfigError as error:
                    inner = error.key.split(".", 1)[1]
                    raise ConfigError(
                        f"gives impossible segments: {model.kind}.{inner} {error.detail}", key=key
                    ) from None
        if self.blocks[0] < 0:
            raise ConfigError(f"must be >= 0, got {self.blocks}", key="blocks")
        if self.blocks[1] > 0 and not any(p > 0 for p in self.probabilities.values()):
            raise ConfigError("must give some block type a weight above 0", key="probabilities")
        return self


LAST_STRAIGHT_FT = 200.0
"""Road a generated street leaves after its last block, so a lap never ends inside a junction or bend."""


def shortest_street_ft(spec: GenerateConfig) -> float:
    """The least road ``spec``'s fewest blocks can take (each after its shortest straight)."""
    lengths = {
        "bend": spec.bend_radius_ft[0] * math.radians(spec.bend_angle_deg[0]),
        "signal": JUNCTION_WIDTH_FT,
        "stop_sign": JUNCTION_WIDTH_FT,
        "speed_sign": 0.0,
    }
    kinds = [k for k, p in spec.probabilities.items() if p > 0]
    block = min((lengths[k] for k in kinds), default=0.0)
    return spec.blocks[0] * (spec.straight_length_ft[0] + block) + LAST_STRAIGHT_FT


STREET_PRESETS: dict[str, dict[str, Any]] = {
    "intersections": {
        "probabilities": {"signal": 1.0},
        "blocks": [3, 4],
        "straight_length_ft": [400.0, 700.0],
    },
    "closely_spaced": {
        "probabilities": {"signal": 1.0},
        "blocks": [5, 7],
        "straight_length_ft": [100.0, 150.0],
    },
    "bends": {
        "probabilities": {"bend": 1.0},
        "blocks": [3, 5],
        "straight_length_ft": [200.0, 500.0],
        "bend_radius_ft": [100.0, 400.0],
        "bend_angle_deg": [45.0, 120.0],
    },
    "mixed": {
        "probabilities": {"signal": 0.4, "stop_sign": 0.2, "bend": 0.3, "speed_sign": 0.1},
        "blocks": [4, 7],
        "straight_length_ft": [200.0, 500.0],
    },
}
"""``road.preset`` NAME = ``road.generate`` with these keys (the rest GenerateConfig's defaults), on
the default 3500 ft road. ``intersections``: 3-4 signals 400-700 ft apart. ``closely_spaced``: 5-7
signals, stop lines 140-190 ft apart (100-150 ft straights and 40 ft junctions), closer than the
stopping distance at 44 ft/s (AASHTO stopping sight distance at 30 mph: 200 ft), so the next light
matters before the current one is passed. ``bends``: 3-5 bends of 100-400 ft radius (advisory 23-45
ft/s at f = 0.16) turning 45-120 degrees. ``mixed``: all kinds (signals 0.4, bends 0.3, stop signs
0.2, speed signs 0.1)."""


class RoadConfig(StrictModel):
    """The street: ``segments`` if given, else ``generate``, else ``preset`` (as traffic's count beats its
    density beats its preset), so ``{"road": {"segments": [...]}}`` over the default preset needs no null."""

    segments: list[Segment] | None = Field(
        None,
        description="the segments in order, each a dict with 'type' (straight, bend, signal, stop_sign, "
        "speed_sign) and that type's keys (docs/environment.md, the segment table)",
    )
    generate: GenerateConfig | None = Field(None, description="sample a street from the env's seed on every reset")
    preset: Literal["intersections", "closely_spaced", "bends", "mixed"] | None = Field(
        None, description="a named generate spec (STREET_PRESETS)"
    )

    @field_validator("segments", mode="before")
    @classmethod
    def _parse(cls, value: object) -> object:
        if value is None:
            return None
        if not isinstance(value, list):
            raise ValueError(f"must be a list of segment mappings, got {short_repr(value)}")
        if len(value) > MAX_SEGMENTS:
            raise ValueError(f"must be at most {MAX_SEGMENTS} segments (MAX_SEGMENTS), got {len(value)}")
        segments = [parse_segment(i, raw) for i, raw in enumerate(value)]
        check_layout(segments)
        return segments  # the models: parsed once per config, not per reset

    @model_validator(mode="after")
    def _some_source(self) -> RoadConfig:
        if self.segments is None and self.generate is None and self.preset is None:
            raise ValueError("must set one of 'segments', 'generate', 'preset'")
        return self

    PRESETS: ClassVar[dict[str, dict[str, Any]]] = STREET_PRESETS
    GENERATE: ClassVar[type[GenerateConfig]] = GenerateConfig
    _preset_spec: GenerateConfig | None = PrivateAttr(None)

    def generate_spec(self) -> GenerateConfig | None:
        """The generate spec this road samples from (a preset's, validated once), or None for fixed segments."""
        if self.segments is not None:
            return None
        if self.generate is not None:
            return self.generate
        if self._preset_spec is None:
            self._preset_spec = self.GENERATE(**self.PRESETS[self.preset])
        return self._preset_spec

    def fixed_segments(self) -> list[_Segment] | None:
        """The fixed segments' models (immutable, parsed when the config was), or None."""
        return None if self.segments is None else list(self.segments)


STREET_PERCEPT_DESCRIPTIONS = {
    "distance_to_stop_line": "front bumper to the next stop line ahead (ft); the sensor range when none in range",
    "stop_line_kind": "that stop line's kind: 0 none in range, 1 traffic light, 2 stop sign",
    "light_state": "that stop line's light: 0 none, 1 green, 2 yellow, 3 red",
    "light_time": "seconds the light has been in that state; 0 when none",
    "distance_to_bend": "front bumper to the next bend's start (ft); 0 inside one; the sensor range when none",
    "bend_advisory_speed": "that bend's advisory speed sqrt(g R (e + f)) (ft/s); the top speed when none",
    "speed_limit": "the speed limit where the robot is (ft/s)",
}
STREET_PERCEPTS = tuple(STREET_PERCEPT_DESCRIPTIONS)
STREET_PERCEPT_FEATURES = {
    "distance_to_stop_line": ("signal", "stop_sign"),
    "stop_line_kind": ("signal", "stop_sign"),
    "light_state": ("signal",),
    "light_time": ("signal",),
    "distance_to_bend": ("bend",),
    "bend_advisory_speed": ("bend",),
    "speed_limit": ("speed_sign", "straight_limit"),
}
"""Which road features make a street percept active (it is refused on a road without them)."""

URBAN_SPEED_LIMIT_FTPS = 44.0
"""30 mph, the common US urban default limit (e.g. most states' statutory limit in business districts)."""

STANDARD_GRAVITY_FTPS2 = 32.174
"""g in ft/s^2 (9.80665 m/s^2, the standard value)."""


class StreetConfig(PharosConfig):
    """``pharos-street-v0``: one lane through signals, stop signs, speed signs and bends."""

    ALLOWED_PERCEPTS: ClassVar[tuple[str, ...]] = SINGLE_LANE_PERCEPTS + STREET_PERCEPTS

    road: RoadConfig = Field(RoadConfig(preset="mixed"), description="the street (the road.* keys)")
    speed_limit_ftps: Number = Field(
        URBAN_SPEED_LIMIT_FTPS,
        ge=MIN_SPEED_LIMIT_FTPS,
        le=131.2,
        description="the limit at the street's start (URBAN_SPEED_LIMIT_FTPS: 30 mph)",
    )
    percepts: list[str] | None = Field(
        None,
        description="observation components; null: speed, gap_ahead and every street percept the road's "
        "features make active (docs/environment.md)",
    )
    traffic: TrafficConfig | None = Field(
        TrafficConfig(preset="light", desired_speed_ftps=[30.0, 44.0]),
        description="light traffic (6 vehicles/mile/lane) at desired speeds 30..44 ft/s, obeying the street's rules",
    )
    time_reward: Number = Field(
        V1_TIME_REWARD,
        ge=-MAX_REWARD_WEIGHT,
        le=0,
        description="reward per second of lap time (V1_TIME_REWARD, as the v1 tasks): a red light's wait costs, "
        "and of two clean laps the faster returns more",
    )
    side_friction: Number = Field(
        0.16,
        gt=0,
        le=0.5,
        description="design side-friction factor f of the bend advisory speed sqrt(g R (e + f)); AASHTO Green "
        "Book (2018) figure 3-6: 0.16 at 45 mph (low-speed urban streets: 0.16-0.32)",
    )
    superelevation: Number = Field(
        0.0, ge=0, le=0.12, description="bend superelevation e; AASHTO allows 0 on low-speed urban streets"
    )
    skid_friction: Number = Field(
        0.5,
        gt=0,
        le=1.2,
        description="friction at which a car leaves the road in a bend: above sqrt(g R (e + skid_friction)) it "
        "crashes. Chosen here: about wet pavement's friction at 30 mph (dry is about 0.7-0.9)",
    )
    bend_speed_margin_ftps: Number = Field(
        3.0, ge=0, le=50, description="a bend is driven too fast above advisory + this margin. Chosen here"
    )
    bend_speed_reward: Number = Field(
        -2.0,
        ge=-MAX_REWARD_WEIGHT,
        le=0,
        description="reward per second in a bend above advisory + margin (as speed_limit_reward)",
    )
    violation_reward: Number = Field(
        -5.0,
        ge=-MAX_REWARD_WEIGHT,
        le=0,
        description="reward per violation (red light run, stop sign not stopped at). Chosen here: half a "
        "collision, more than the time a stop costs",
    )
    stop_speed_ftps: Number = Field(
        1.0, gt=0, le=10, description="a stop at a stop sign is a speed below this. Chosen here (0.7 mph)"
    )
    stop_zone_ft: Number = Field(
        30.0, gt=0, le=200, description="the stop must be within this distance before the line. Chosen here"
    )

    @model_validator(mode="after")
    def _street(self) -> StreetConfig:
        fixed = self.road.fixed_segments()
        if fixed is not None:
            check_layout(fixed, float(self.segment_length_ft), where="road.segments.")
            for i, segment in enumerate(fixed):
                self._below_top_speed(getattr(segment, "speed_limit_ftps", None), f"road.segments.{i}.speed_limit_ftps")
        spec = self.road.generate_spec()
        if self.road.generate is not None:
            self._below_top_speed(spec.speed_limit_ftps[1], "road.generate.speed_limit_ftps")
        if spec is not None:
            shortest = shortest_street_ft(spec)
            if shortest > self.segment_length_ft:
                raise ConfigError(
                    f"{spec.blocks[0]} blocks need at least {shortest:g} ft of road, more than "
                    f"'segment_length_ft' ({self.segment_length_ft:g})",
                    key="road.generate.blocks",
                )
        self._check_rule_work(fixed, spec)
        check_percept_names(self.percept_names(), self.ALLOWED_PERCEPTS)
        if self.percepts is not None:
            features = self.features()
            for name in self.percepts:
                need = STREET_PERCEPT_FEATURES.get(name)
                if need is not None and not features & set(need):
                    raise ConfigError(
                        f"{short_repr(name)} needs a {' or '.join(need)} on the road, and this road has none",
                        key="percepts",
                    )
        return self

    def _check_rule_work(self, fixed: list[_Segment] | None, spec: GenerateConfig | None) -> None:
        """The street's rules cost each vehicle a check per limit change, stop line and bend ahead every
        frame: bound their product (MAX_RULE_CHECKS_PER_STEP), as the pair bound bounds vehicle pairs."""
        if fixed is not None:
            ruled = [s for s in fixed if s.kind != "straight" or getattr(s, "speed_limit_ftps", None) is not None]
            features, key = len(ruled), "road.segments"
        else:
            features, key = spec.blocks[1], "road.generate.blocks"
        vehicles, _ = self.most_vehicles()
        frames, per = self.frames_per_step()
        checks = vehicles * frames * (1 + features)
        if checks > MAX_RULE_CHECKS_PER_STEP:
            raise ConfigError(
                f"{'has' if fixed is not None else 'gives up to'} {features} limit changes, stop lines and bends: with "
                f"{vehicles} vehicles at {frames} physics frames per {per} that makes {checks:,} rule checks per "
                f"step, more than {MAX_RULE_CHECKS_PER_STEP:,} (MAX_RULE_CHECKS_PER_STEP); "
                "use fewer segments, vehicles or frames",
                key=key,
            )

    def _below_top_speed(self, limit: float | None, key: str) -> None:
        """A limit the robot cannot exceed would make the ``speed_limit`` percept read the clipped top speed."""
        if limit is not None and limit >= self.top_speed_ftps:
            raise ConfigError(f"({limit:g}) must be below top_speed_ftps ({self.top_speed_ftps:g})", key=key)

    def features(self) -> set[str]:
        """The segment kinds this road can contain ("straight_limit": a straight with its own limit)."""
        fixed = self.road.fixed_segments()
        if fixed is not None:
            kinds = {s.kind for s in fixed}
            if any(s.kind == "straight" and s.speed_limit_ftps is not None for s in fixed):
                kinds.add("straight_limit")
            return kinds
        spec = self.road.generate_spec()
        kinds = {k for k, p in spec.probabilities.items() if p > 0} if spec.blocks[1] > 0 else set()
        return kinds | {"straight"}

    def percept_names(self) -> tuple[str, ...]:
        """The configured percepts, or speed, gap_ahead and the street percepts active on this road."""
        if self.percepts is not None:
            return tuple(self.percepts)
        features = self.features()
        active = [n for n in STREET_PERCEPTS if features & set(STREET_PERCEPT_FEATURES[n])]
        return ("speed", "gap_ahead", *active)


class StreetActivePerceptionConfig(ActivePerceptionConfig):
    """The perceptual subcycle of ``pharos-street-active-v0``: as the multi-lane task's, with the
    street's sensors (``envs.sensors.STREET_SENSOR_PERCEPTS``)."""

    SENSORS: ClassVar[dict[str, tuple[str, ...]]] = STREET_SENSOR_PERCEPTS

    sensors: list[StrictStr] | None = Field(
        None,
        min_length=1,
        description="sensors the agent may request, one action each (envs.sensors.STREET_SENSOR_PERCEPTS); "
        "null: ahead_own_lane and the street sensors whose percepts the road's features make active, as "
        "pharos-street-v0's default percepts (next_light with signals or stop signs, next_bend with bends, "
        "speed_limit with speed signs), so the sensors return the passive task's percepts (plus closing_speed)",
    )


class StreetActiveConfig(StreetConfig):
    """``pharos-street-active-v0``: pharos-street-v0 with perceptual requests as actions."""

    active_perception: StreetActivePerceptionConfig = Field(
        StreetActivePerceptionConfig(), description="the perceptual subcycle (the active_perception.* rows)"
    )

    @model_validator(mode="after")
    def _percepts_unused(self) -> StreetActiveConfig:
        check_active_task(self, "pharos-street-active-v0", StreetConfig.model_fields["percepts"].default)
        return self

    def sensor_names(self) -> tuple[str, ...]:
        """The configured sensors, or ahead_own_lane and the street sensors of the road's active percepts."""
        if self.active_perception.sensors is not None:
            return tuple(self.active_perception.sensors)
        active = set(self.percept_names())
        return tuple(n for n in STREET_ROAD_SENSORS if n == "ahead_own_lane" or active & set(STREET_SENSOR_PERCEPTS[n]))
