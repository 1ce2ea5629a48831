"""``pharos-street-v1``'s config: v0's keys plus cross traffic, the all-red interval, legal holding,
the early violation term, the v1 percepts and the presets named after the paper's words.

All-red clearance (``all_red_s``; ITE, *Traffic Engineering Handbook*, 7th ed. 2016, the change and
clearance interval): the red clearance is ``r = (W + L) / v``, W the junction width crossed, L the
design vehicle length (20 ft), v the approach speed. With the default 40 ft junction and the 44 ft/s
(30 mph) urban limit, ``r = (40 + 20) / 44 = 1.36 s``; a car entering at the last instant of yellow
at the limit has then cleared the junction before the cross street gets green. ``all_red_s: null``
(the default) computes r per junction from its ``width_ft`` and the speed limit at its stop line.

Cross capacity (a flow "the junction cannot hold"): one cross lane passes at most the IDM saturation
flow ``3600 v / (s0 + v T)`` vehicles/h while it has green (s0 = highway-env's DISTANCE_WANTED 10 m,
T = TIME_WANTED 1.5 s, v the lowest cross desired speed: 1388 veh/h at 30 ft/s; HCM's base
saturation flow is 1900), so at a signal at most that x cross green / cycle.
"""

from __future__ import annotations

from typing import Annotated, Any, ClassVar, Literal

from highway_env.vehicle.behavior import IDMVehicle
from pydantic import Field, StrictBool, StrictStr, model_validator

from envs.env_config import MAX_REWARD_WEIGHT, Number, SpeedFtps
from envs.percepts import SINGLE_LANE_PERCEPTS
from envs.street.config import (
    JUNCTION_WIDTH_FT,
    STREET_PERCEPT_FEATURES,
    STREET_PERCEPTS,
    STREET_PRESETS,
    GenerateConfig,
    RoadConfig,
    StreetConfig,
)
from envs.units import FT_PER_M
from icarus_common.errors import ConfigError, StrictModel

ITE_VEHICLE_LENGTH_FT = 20.0
"""L of ITE's red clearance formula (the design passenger car, 20 ft)."""


def ite_all_red_s(width_ft: float, approach_speed_ftps: float) -> float:
    """ITE red clearance ``(W + L) / v`` in s (W junction width, L = 20 ft, v approach speed)."""
    return (float(width_ft) + ITE_VEHICLE_LENGTH_FT) / float(approach_speed_ftps)


def saturation_flow_vph(speed_ftps: float) -> float:
    """IDM's saturation flow of one lane at ``speed_ftps``: 3600 v / (s0 + v T) vehicles/h."""
    v = float(speed_ftps) / FT_PER_M
    return 3600.0 * v / (IDMVehicle.DISTANCE_WANTED + v * IDMVehicle.TIME_WANTED)


def cross_green_s(red_s: float, yellow_s: float, all_red_s: float) -> float:
    """The cross street's green inside our red: all-red, cross green, cross yellow (our yellow_s), all-red."""
    return float(red_s) - 2.0 * float(all_red_s) - float(yellow_s)


class CrossTrafficConfig(StrictModel):
    """Vehicles on the cross street of each junction (envs/street/cross_traffic.py)."""

    flow_vph: Number = Field(
        200.0,
        ge=0,
        le=3600,
        description="arrivals per hour on each cross lane (Poisson), at signals with cross_traffic and at "
        "stop signs; 0: none. Chosen here: a light collector street, within every v1 preset's cross capacity",
    )
    desired_speed_ftps: Annotated[list[SpeedFtps], Field(min_length=2, max_length=2)] = Field(
        [30.0, 44.0], description="[low, high] IDM desired speed of a cross vehicle (uniform), as the street's zombies"
    )
    all_red_s: Number | None = Field(
        None,
        ge=0,
        le=60,
        description="all-red between our yellow and the cross green (and between the cross yellow and our "
        "green); null: ITE's (W + 20 ft) / v per junction (1.36 s at 40 ft and 44 ft/s)",
    )
    at_stop_signs: StrictBool = Field(True, description="stop signs get cross vehicles (a two-way stop)")
    gap_margin_s: Number = Field(
        2.0,
        ge=0,
        le=30,
        description="a cross gap is enough when every approaching cross car reaches the street's lane more "
        "than this after the robot, accelerating at 10 ft/s^2, has cleared the junction. Chosen here "
        "(with the clearing time about HCM's 6.5 s critical headway for a two-lane major street)",
    )

    @model_validator(mode="after")
    def _ordered(self) -> CrossTrafficConfig:
        low, high = self.desired_speed_ftps
        if low > high:
            raise ConfigError(
                f"must be [low, high] with low <= high, got {self.desired_speed_ftps}",
                key="cross_traffic.desired_speed_ftps",
            )
        return self


class GenerateV1Config(GenerateConfig):
    """v0's generate spec with a fixed block ``sequence`` and the v1 light timings."""

    green_s: Annotated[list[Number], Field(min_length=2, max_length=2)] = Field(
        [10.0, 20.0], description="[low, high] green time. Chosen here"
    )
    red_s: Annotated[list[Number], Field(min_length=2, max_length=2)] = Field(
        [15.0, 25.0],
        description="[low, high] red time (it holds both all-reds, the cross green and yellow). Chosen here",
    )
    sequence: list[Literal["bend", "signal", "stop_sign", "speed_sign"]] | None = Field(
        None, min_length=1, description="the blocks in this order (repeating); null: drawn with 'probabilities'"
    )
    other_vehicles: StrictBool = Field(
        True, description="false: no zombies and no cross vehicles, whatever 'traffic' and 'cross_traffic' say"
    )


STREET_V1_PRESETS: dict[str, dict[str, Any]] = {
    "intersection_no_traffic": {
        "sequence": ["signal", "stop_sign"],
        "blocks": [2, 2],
        "straight_length_ft": [400.0, 700.0],
        "other_vehicles": False,
    },
    "intersections": {
        "probabilities": {"signal": 0.6, "stop_sign": 0.4},
        "blocks": [3, 5],
        "straight_length_ft": [300.0, 600.0],
    },
    "closely_spaced": {
        "probabilities": {"signal": 1.0},
        "blocks": [5, 7],
        "straight_length_ft": [100.0, 150.0],
    },
    "bends": STREET_PRESETS["bends"],
    "mixed": STREET_PRESETS["mixed"],
}
"""``road.preset`` of ``pharos-street-v1`` (paper section 5: "intersections without traffic,
intersections with traffic and closely-spaced intersections"): ``intersection_no_traffic``: one
signal then one stop sign, no other vehicle; ``intersections``: 3-5 signals (0.6) and stop signs
(0.4) with cross vehicles and the street's zombies queueing; ``closely_spaced``: v0's (5-7 signals,
stop lines 140-190 ft apart), with cross vehicles; ``bends`` and ``mixed``: v0's, with cross vehicles
at the signals and stop signs. Light timings: GenerateV1Config's (green 10-20 s, red 15-25 s)."""


class RoadV1Config(RoadConfig):
    """v0's road with the v1 presets and generate spec."""

    PRESETS: ClassVar[dict[str, dict[str, Any]]] = STREET_V1_PRESETS
    GENERATE: ClassVar[type[GenerateConfig]] = GenerateV1Config

    generate: GenerateV1Config | None = Field(None, description="sample a street from the env's seed on every reset")
    preset: Literal["intersection_no_traffic", "intersections", "closely_spaced", "bends", "mixed"] | None = Field(
        None, description="a named generate spec (envs.street.config_v1.STREET_V1_PRESETS)"
    )


V1_PERCEPT_DESCRIPTIONS = {
    "stopping_margin_ft": "distance_to_stop_line minus the stopping distance v^2 / (2 x 20 ft/s^2) (ft); "
    "the sensor range when no line in range",
    "light_time_left_s": "seconds left in that light's yellow; 0 when it is not yellow or none",
    "distance_to_speed_sign": "front bumper to the next speed sign ahead (ft); the sensor range when none",
    "next_speed_limit": "that sign's limit (ft/s); the limit here when none in range",
    "cross_gap_enough": "at a stop sign ahead: 0 none in range, 1 the cross gap is not enough, 2 it is",
}
V1_PERCEPTS = tuple(V1_PERCEPT_DESCRIPTIONS)
V1_OPT_IN_PERCEPT_DESCRIPTIONS = {
    "stopped_at_sign": "at a stop sign: 0 none ahead in range, 1 ahead and not yet stopped in its zone, 2 ahead "
    "and stopped (the rule is met; what is left is the cross gap); in its junction (front past the line, rear not "
    "yet past the far side): 3 the cross gap is enough to clear it, 4 it is not",
}
"""Percepts of ``pharos-street-v1`` that only a ``percepts:`` list turns on (never in the default
observation, which stays what the committed v1 results were made on)."""
V1_OPT_IN_PERCEPTS = tuple(V1_OPT_IN_PERCEPT_DESCRIPTIONS)
V1_PERCEPT_FEATURES = {
    "stopping_margin_ft": ("signal", "stop_sign"),
    "light_time_left_s": ("signal",),
    "distance_to_speed_sign": ("speed_sign",),
    "next_speed_limit": ("speed_sign",),
    "cross_gap_enough": ("stop_sign",),
    "stopped_at_sign": ("stop_sign",),
}

HARD_BRAKING_FTPS2 = 20.0
"""The hardest command's braking (envs.ACCELERATIONS_FTPS2[0]): stopping distances are v^2 / 40."""


class StreetV1Config(StreetConfig):
    """``pharos-street-v1``: v0's street with cross vehicles, legal holding, the early violation term."""

    ALLOWED_PERCEPTS: ClassVar[tuple[str, ...]] = (
        SINGLE_LANE_PERCEPTS + STREET_PERCEPTS + V1_PERCEPTS + V1_OPT_IN_PERCEPTS
    )
    PERCEPT_FEATURES: ClassVar[dict[str, tuple[str, ...]]] = {**STREET_PERCEPT_FEATURES, **V1_PERCEPT_FEATURES}

    road: RoadV1Config = Field(RoadV1Config(preset="mixed"), description="the street (the road.* keys)")
    percepts: list[StrictStr] | None = Field(
        None,
        description="observation components; null: speed, gap_ahead, closing_speed and every street and v1 "
        "percept the road's features make active (docs/environment.md)",
    )
    cross_traffic: CrossTrafficConfig = Field(
        CrossTrafficConfig(), description="vehicles on the cross streets (the cross_traffic.* keys)"
    )
    violation_reward: Number = Field(
        0.0,
        ge=-MAX_REWARD_WEIGHT,
        le=0,
        description="reward per violation at the crossing (info['violations'] counts them); v1: 0, the "
        "penalty is the violation_committed term's",
    )
    violation_committed_reward: Number = Field(
        -5.0,
        ge=-MAX_REWARD_WEIGHT,
        le=0,
        description="reward per violation on the decision after which it became unavoidable (a red, or a "
        "yellow red on arrival at the current speed, with the line nearer than v^2 / 40 + one decision of "
        "travel; a stop sign: at the crossing). v0's violation_reward",
    )
    hold_at_standstill: StrictBool = Field(
        True, description="a braking command at 0 ft/s holds the car at 0, unfiltered and unpenalised"
    )
    fine_gap_bins: StrictBool = Field(
        True,
        description="Icarus' default bins fine below 50 ft of gap (5-10 ft) and in closing speed (5, 10, 20 ft/s); "
        "on in v1",
    )

    @model_validator(mode="after")
    def _v1(self) -> StreetV1Config:
        if self.percepts is not None:
            features = self.features()
            for name in self.percepts:
                need = V1_PERCEPT_FEATURES.get(name)
                if need is not None and not features & set(need):
                    raise ConfigError(
                        f"{name!r} needs a {' or '.join(need)} on the road, and this road has none", key="percepts"
                    )
        fixed = self.road.fixed_segments()
        if fixed is not None:
            check_fixed_junctions(self, fixed)
        else:
            check_generated_junctions(self, self.road.generate_spec())
        return self

    def features(self) -> set[str]:
        spec = self.road.generate_spec()
        sequence = getattr(spec, "sequence", None)
        if sequence:
            return set(sequence) | {"straight"}
        return super().features()

    def percept_names(self) -> tuple[str, ...]:
        if self.percepts is not None:
            return tuple(self.percepts)
        features = self.features()
        active = [n for n in STREET_PERCEPTS + V1_PERCEPTS if features & set(self.PERCEPT_FEATURES[n])]
        return ("speed", "gap_ahead", "closing_speed", *active)

    def other_vehicles(self) -> bool:
        """False on a road whose generate spec turns every other vehicle off (``intersection_no_traffic``)."""
        spec = self.road.generate_spec()
        return spec is None or bool(getattr(spec, "other_vehicles", True))


def _all_red_s(settings: StreetV1Config, width_ft: float, limit_ftps: float) -> float:
    configured = settings.cross_traffic.all_red_s
    return ite_all_red_s(width_ft, limit_ftps) if configured is None else float(configured)


def _check_signal(settings: StreetV1Config, where: str, timing: tuple, red_key: str, flow: float) -> None:
    """The all-red must leave a cross green; the cross ``flow`` must fit through it.
    ``timing``: (green, yellow, red, all-red) in s."""
    green, yellow, red, all_red = (float(t) for t in timing)
    cross = cross_green_s(red, yellow, all_red)
    if cross <= 0:
        raise ConfigError(
            f"2 x {all_red:.3g} s all-red + {yellow:g} s cross yellow leave no cross green in {red_key} {red:g} s"
            f"{where}",
            key="cross_traffic.all_red_s",
        )
    capacity = saturation_flow_vph(settings.cross_traffic.desired_speed_ftps[0]) * cross / (green + yellow + red)
    if flow > capacity:
        raise ConfigError(
            f"{flow:g} vehicles/h per cross lane is more than the junction{where} can pass, {capacity:.0f} "
            f"(saturation flow x cross green {cross:.3g} s / cycle {green + yellow + red:g} s)",
            key="cross_traffic.flow_vph",
        )


def _check_stop_sign_flow(settings: StreetV1Config, where: str) -> None:
    flow = float(settings.cross_traffic.flow_vph)
    capacity = saturation_flow_vph(settings.cross_traffic.desired_speed_ftps[0])
    if settings.cross_traffic.at_stop_signs and flow > capacity:
        raise ConfigError(
            f"{flow:g} vehicles/h per cross lane{where} is more than a cross lane can carry, {capacity:.0f} "
            "(IDM's saturation flow)",
            key="cross_traffic.flow_vph",
        )


def check_fixed_junctions(settings: StreetV1Config, segments) -> None:
    """Each fixed signal's all-red and cross capacity, each stop sign's cross flow."""
    limit = float(settings.speed_limit_ftps)
    flow = float(settings.cross_traffic.flow_vph)
    for i, seg in enumerate(segments):
        if getattr(seg, "speed_limit_ftps", None) is not None:
            limit = float(seg.speed_limit_ftps)
        where = f" of road.segments.{i} ({seg.kind})"
        if seg.kind == "signal":
            timing = (seg.green_s, seg.yellow_s, seg.red_s, _all_red_s(settings, seg.width_ft, limit))
            _check_signal(settings, where, timing, "red_s", flow if seg.cross_traffic else 0.0)
        elif seg.kind == "stop_sign":
            _check_stop_sign_flow(settings, where)


def check_generated_junctions(settings: StreetV1Config, spec: GenerateConfig) -> None:
    """The worst draw of a generate spec: the shortest red, the longest green and yellow, the lowest limit."""
    kinds = {k for k, p in spec.probabilities.items() if p > 0} | set(getattr(spec, "sequence", None) or ())
    vehicles = bool(getattr(spec, "other_vehicles", True))
    lowest = float(settings.speed_limit_ftps)
    if "speed_sign" in kinds:
        lowest = min(lowest, float(spec.speed_limit_ftps[0]))
    if "signal" in kinds:
        all_red = _all_red_s(settings, JUNCTION_WIDTH_FT, lowest)
        timing = (spec.green_s[1], spec.yellow_s[1], spec.red_s[0], all_red)
        flow = float(settings.cross_traffic.flow_vph) if spec.cross_traffic and vehicles else 0.0
        _check_signal(settings, "", timing, "road.generate.red_s's low", flow)
    if "stop_sign" in kinds and vehicles:
        _check_stop_sign_flow(settings, "")
