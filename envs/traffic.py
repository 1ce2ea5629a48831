"""Seeded random traffic (the ``traffic:`` config section): what one lap's zombies are, and where.

Everything is drawn from the generator handed in (the env's ``np_random``), in a fixed order, so
the same reset seed gives the same traffic and the v0 tasks (``traffic: null``) draw nothing here.
Placement is constructive, never rejection sampling: ``k`` cars in a lane of usable length ``A``
with ``s`` = min gap + car length between centres are ``first + u_(i) + i x s`` for ``k`` sorted
uniform draws ``u`` in ``[0, A - (k - 1) s]`` (uniform over every placement that keeps the gaps), so
placement cannot loop; a count that cannot fit is refused by the config check before any reset.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING

import numpy as np

from icarus_common.errors import ConfigError

if TYPE_CHECKING:  # for annotations only: envs.env_config imports this module
    from envs.env_config import TrafficConfig

FT_PER_MILE = 5280.0

CAR_LENGTH_FT = 5.0 / 0.3048
"""highway-env's ``Vehicle.LENGTH`` (5 m) in feet."""

TRAFFIC_PRESETS: dict[str, float] = {"light": 6.0, "medium": 12.0, "heavy": 20.0}
"""Densities of ``traffic.preset``, vehicles per mile per lane: the middles of the Highway Capacity
Manual's (HCM 6th ed., exhibit 12-15) levels of service A (<= 11 pc/mi/ln, free flow), B (11-18) and
C (18-26, stable flow): traffic a driver can still pass. Denser levels (D, E: up to 45 pc/mi/ln) are
reachable with ``traffic.density_vpmpl``."""


@dataclass(frozen=True)
class LapTraffic:
    """One lap's zombies, ordered by lane then position (plain Python: it goes into ``info``)."""

    lanes: list[int]
    positions_ft: list[float]
    desired_speeds_ftps: list[float]
    politeness: list[float]
    time_headway_s: list[float]

    @property
    def count(self) -> int:
        return len(self.lanes)

    def to_dict(self) -> dict:
        return {"count": self.count, **{f.name: list(getattr(self, f.name)) for f in fields(self)}}


def region_ft(traffic: TrafficConfig, segment_length_ft: float) -> tuple[float, float]:
    """(first, last) zombie centre positions; ValueError naming the key if the region is empty."""
    end = segment_length_ft - CAR_LENGTH_FT
    last = end if traffic.last_position_ft is None else float(traffic.last_position_ft)
    if last > end:
        raise ConfigError(
            key="traffic.last_position_ft",
            message=f"({last:g}) must be at most {end:g}: the segment's end "
            f"({segment_length_ft:g} ft) minus a {CAR_LENGTH_FT:.1f} ft car",
        )
    if last < traffic.first_position_ft:
        raise ConfigError(
            key="traffic.last_position_ft",
            message=f"({last:g}) must be at least 'traffic.first_position_ft' ({traffic.first_position_ft:g})",
        )
    return float(traffic.first_position_ft), last


def spacing_ft(traffic: TrafficConfig) -> float:
    return float(traffic.min_gap_ft) + CAR_LENGTH_FT


def lane_capacity(traffic: TrafficConfig, segment_length_ft: float) -> int:
    """Most zombies one lane's region holds with the minimum gap."""
    first, last = region_ft(traffic, segment_length_ft)
    return math.floor((last - first) / spacing_ft(traffic) + 1e-9) + 1


def density_vpmpl(traffic: TrafficConfig) -> float | None:
    """The density used (density_vpmpl, else the preset's), None when ``count`` decides."""
    if traffic.count is not None:
        return None
    if traffic.density_vpmpl is not None:
        return float(traffic.density_vpmpl)
    if traffic.preset is not None:
        return TRAFFIC_PRESETS[traffic.preset]
    raise ConfigError(key="traffic", message="needs one of 'traffic.count', 'traffic.density_vpmpl', 'traffic.preset'")


def mean_count(traffic: TrafficConfig, segment_length_ft: float, lanes: int) -> float:
    """Expected zombies per lap before presence_probability (the count itself, or density x lanes x miles)."""
    density = density_vpmpl(traffic)
    if density is None:
        return float(traffic.count)
    first, last = region_ft(traffic, segment_length_ft)
    return density * lanes * (last - first) / FT_PER_MILE


def most_zombies(traffic: TrafficConfig, segment_length_ft: float, lanes: int) -> int:
    """The most zombies a lap can have; ValueError naming the key and the limit for traffic that cannot fit."""
    capacity = lanes * lane_capacity(traffic, segment_length_ft)
    density = density_vpmpl(traffic)
    if density is None:
        if traffic.count > capacity:
            first, last = region_ft(traffic, segment_length_ft)
            raise ConfigError(
                key="traffic.count",
                message=f"({traffic.count}) is more than the {capacity} zombies that fit: "
                f"{lanes} lane(s) x {capacity // lanes} between {first:g} and {last:g} ft at "
                f"traffic.min_gap_ft {traffic.min_gap_ft:g} + a {CAR_LENGTH_FT:.1f} ft car",
            )
        return int(traffic.count)
    jam = FT_PER_MILE / spacing_ft(traffic)
    if density > jam:
        key = "traffic.density_vpmpl" if traffic.density_vpmpl is not None else "traffic.preset"
        raise ConfigError(
            key=key,
            message=f"({density:g} vehicles/mile/lane) is above the jam density {jam:.1f} at "
            f"traffic.min_gap_ft {traffic.min_gap_ft:g} (5280 / (min gap + {CAR_LENGTH_FT:.1f} ft car))",
        )
    return capacity


def draw_traffic(traffic: TrafficConfig, segment_length_ft: float, lanes: int, rng: np.random.Generator) -> LapTraffic:
    """One lap's traffic from ``rng``. Draw order (fixed): count, presence, lanes, positions per lane,
    desired speeds, politeness, time headways."""
    capacity_per_lane = lane_capacity(traffic, segment_length_ft)
    capacity = lanes * capacity_per_lane
    if density_vpmpl(traffic) is None:
        n = int(traffic.count)
    else:
        n = min(int(rng.poisson(mean_count(traffic, segment_length_ft, lanes))), capacity)
    if traffic.presence_probability < 1.0 and n:
        n = int(np.count_nonzero(rng.random(n) < traffic.presence_probability))
    per_lane = [0] * lanes
    for _ in range(n):  # uniform over the lanes with room left: n <= capacity, so always one
        open_lanes = [lane for lane in range(lanes) if per_lane[lane] < capacity_per_lane]
        per_lane[open_lanes[int(rng.integers(len(open_lanes)))]] += 1
    first, last = region_ft(traffic, segment_length_ft)
    s = spacing_ft(traffic)
    lane_ids: list[int] = []
    positions: list[float] = []
    for lane, k in enumerate(per_lane):
        if not k:
            continue
        slack = max(last - first - (k - 1) * s, 0.0)
        u = np.sort(rng.uniform(0.0, slack, size=k))
        lane_ids += [lane] * k
        positions += [float(x) for x in first + u + np.arange(k) * s]

    def uniform(bounds: list[float]) -> list[float]:
        return [float(x) for x in rng.uniform(bounds[0], bounds[1], size=n)]

    return LapTraffic(
        lanes=lane_ids,
        positions_ft=positions,
        desired_speeds_ftps=uniform(traffic.desired_speed_ftps),
        politeness=uniform(traffic.politeness),
        time_headway_s=uniform(traffic.time_headway_s),
    )
