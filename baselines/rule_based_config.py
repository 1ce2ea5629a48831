"""The ``agent`` section of a rule-based experiment (``algorithm: rule_based``): IDM and MOBIL parameters.

Public units are the project's (ft, ft/s, ft/s^2, s); the driver converts to highway-env's SI units.
Defaults are highway-env's ``IDMVehicle`` constants unless the description says why not.
"""

from __future__ import annotations

from pydantic import Field

from envs.percepts import MAX_SPEED_FTPS
from envs.units import m_to_ft
from icarus_common.errors import Real, StrictModel

MAX_ACCELERATION_FTPS2 = 100.0
"""Any acceleration here: 100 ft/s^2 is 3 g, beyond any car's tyres (the robot's largest command is 20)."""

MAX_DISTANCE_FT = 1e4
"""Any gap a driver keeps: 10,000 ft is two miles."""

MAX_TIME_S = 3600.0
"""Any time: an hour, the longest lap (max_lap_time_s)."""


class RuleBasedConfig(StrictModel):
    desired_speed_ftps: Real | None = Field(
        None,
        gt=0,
        le=MAX_SPEED_FTPS,
        description="IDM desired speed; None = the env's speed limit (chosen here: the expert aims for the limit)",
    )
    max_acceleration_ftps2: Real = Field(
        20.0,
        gt=0,
        le=MAX_ACCELERATION_FTPS2,
        description=(
            "IDM maximum acceleration a (chosen here: 20 ft/s^2, the robot's largest command; highway-env's "
            "COMFORT_ACC_MAX 3 m/s^2 = 9.8 ft/s^2 would take twice as long to reach the limit and, rounded "
            "to the 5 ft/s^2 command steps, settle at 62.5 ft/s instead of 65)"
        ),
    )
    comfortable_deceleration_ftps2: Real = Field(
        m_to_ft(5.0),
        gt=0,
        le=MAX_ACCELERATION_FTPS2,
        description="IDM comfortable deceleration b (highway-env's COMFORT_ACC_MIN -5 m/s^2 = 16.4 ft/s^2)",
    )
    time_headway_s: Real = Field(
        1.5, ge=0, le=MAX_TIME_S, description="IDM desired time headway T (highway-env's TIME_WANTED 1.5 s)"
    )
    jam_distance_ft: Real = Field(
        m_to_ft(5.0),
        ge=0,
        le=MAX_DISTANCE_FT,
        description="IDM minimum bumper-to-bumper gap s0 (highway-env's DISTANCE_WANTED 5 m + car length; "
        "the length is added as there)",
    )
    delta: Real = Field(4.0, gt=0, le=100, description="IDM acceleration exponent (highway-env's DELTA 4)")
    lane_changes: bool = Field(True, description="MOBIL lane changes on multi-lane tasks (ignored on one lane)")
    politeness: Real = Field(0.0, ge=0, le=1, description="MOBIL politeness p (highway-env's POLITENESS 0)")
    lane_change_min_gain_ftps2: Real = Field(
        m_to_ft(0.2),
        ge=0,
        le=MAX_ACCELERATION_FTPS2,
        description="MOBIL acceleration-gain threshold (highway-env's LANE_CHANGE_MIN_ACC_GAIN 0.2 m/s^2)",
    )
    lane_change_max_braking_imposed_ftps2: Real = Field(
        m_to_ft(2.0),
        ge=0,
        le=MAX_ACCELERATION_FTPS2,
        description="MOBIL safety: largest braking imposed on the new follower "
        "(highway-env's LANE_CHANGE_MAX_BRAKING_IMPOSED 2 m/s^2)",
    )
    lane_change_delay_s: Real = Field(
        1.0,
        ge=0,
        le=MAX_TIME_S,
        description="least time between lane-change decisions (highway-env's LANE_CHANGE_DELAY 1 s)",
    )
