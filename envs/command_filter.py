"""Command filtering, the paper's central point about Pharos/R (section 2).

Ulysses never sent inappropriate requests, so Pharos crashed on some (a right change from the
rightmost lane). A learner sends everything: an inappropriate request must never raise and must not
be executed in its harmful part; it earns an immediate penalty instead. Only the harmful part is
dropped: braking at a standstill executes as 0 ft/s^2; a refused lane change keeps its acceleration.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from envs.kinematics_1d import advance

BRAKE_AT_STANDSTILL = "brake_at_standstill"
LEFT_FROM_LEFTMOST_LANE = "left_from_leftmost_lane"
RIGHT_FROM_RIGHTMOST_LANE = "right_from_rightmost_lane"
LANE_CHANGE_IN_PROGRESS = "lane_change_in_progress"
REAR_END_UNAVOIDABLE = "rear_end_unavoidable"
RED_LIGHT_UNAVOIDABLE = "red_light_unavoidable"
STOP_SIGN_UNAVOIDABLE = "stop_sign_unavoidable"
CROSS_GAP_UNSAFE = "cross_gap_unsafe"
FILTER_REASONS = (BRAKE_AT_STANDSTILL, LEFT_FROM_LEFTMOST_LANE, RIGHT_FROM_RIGHTMOST_LANE, LANE_CHANGE_IN_PROGRESS)
"""Every reason string ``info["filtered"]`` may contain without the shield (stable names: agents and
logs match on them)."""
SHIELD_REASONS = (REAR_END_UNAVOIDABLE, RED_LIGHT_UNAVOIDABLE, STOP_SIGN_UNAVOIDABLE, CROSS_GAP_UNSAFE)
"""The reasons the safety shield (``filter.shield: true``) adds; the last two only with
``filter.shield_stop_signs: true``."""


@dataclass
class FilterResult:
    """The executed part of a command, why anything was dropped, and the immediate penalties (<= 0)."""

    acceleration_ftps2: float
    lane_change: str
    reasons: list[str] = field(default_factory=list)
    longitudinal_penalty: float = 0.0
    lateral_penalty: float = 0.0

    @property
    def immediate_penalty(self) -> float:
        return self.longitudinal_penalty + self.lateral_penalty


def filter_command(
    acceleration_ftps2: float,
    lane_change: str,
    *,
    speed_ftps: float,
    lane: int,
    lanes_count: int,
    lane_change_active: bool,
    longitudinal_penalty: float,
    lateral_penalty: float,
) -> FilterResult:
    """Check a decoded command against the robot's state; at most one reason per part.

    Lane 0 is the leftmost lane. A lane change at the road edge is reported as such even if a lane
    change is also under way (the edge is the more basic mistake).
    """
    result = FilterResult(acceleration_ftps2, lane_change)
    if acceleration_ftps2 < 0.0 and speed_ftps <= 0.0:
        result.acceleration_ftps2 = 0.0
        result.reasons.append(BRAKE_AT_STANDSTILL)
        result.longitudinal_penalty = longitudinal_penalty
    reason = None
    if lane_change == "left" and lane <= 0:
        reason = LEFT_FROM_LEFTMOST_LANE
    elif lane_change == "right" and lane >= lanes_count - 1:
        reason = RIGHT_FROM_RIGHTMOST_LANE
    elif lane_change != "keep" and lane_change_active:
        reason = LANE_CHANGE_IN_PROGRESS
    if reason is not None:
        result.lane_change = "keep"
        result.reasons.append(reason)
        result.lateral_penalty = lateral_penalty
    return result


# The safety shield (``filter.shield``) --------------------------------------------------------------
# Paper section 2: "if the effect of such command would be catastrophic, then it must be filtered
# out". The shield refuses an acceleration after which a rear-end collision or a red-light violation
# (with ``filter.shield_stop_signs``, also a stop-sign violation or entering a stop sign's junction
# without a cross gap) can no longer be avoided, whatever the robot commands afterwards; it is off by default.

HARDEST_BRAKING_FTPS2 = 20.0
"""The hardest deceleration in the command set (paper section 3: -20 ft/s^2)."""
HARDEST_ACCELERATION_FTPS2 = 20.0
"""The hardest acceleration in the command set (+20 ft/s^2): the fastest way over a line on yellow."""


@dataclass(frozen=True)
class ShieldFacts:
    """What the shield reads about the robot's surroundings (ft, ft/s, s); None: nothing ahead.

    ``stop_sign_ft``: ft from the front to the next stop line when it is a stop sign (None: it is not,
    or ``filter.shield_stop_signs`` is off); ``stop_sign_stopped``: the street's rules have recorded
    the stop there; ``cross_gap_enough``: the cross gap lets the robot go now (True without cross traffic)."""

    speed_ftps: float
    top_speed_ftps: float
    interval_s: float
    leader_gap_ft: float | None = None
    leader_speed_ftps: float = 0.0
    leader_braking_ftps2: float = 0.0
    stop_line_ft: float | None = None
    light_state: str | None = None
    yellow_left_s: float = 0.0
    stop_sign_ft: float | None = None
    stop_sign_stopped: bool = False
    cross_gap_enough: bool = True


def closest_gap_ft(facts: ShieldFacts, acceleration_ftps2: float) -> float:
    """The smallest bumper gap to the leader (holding its speed) if the robot runs ``acceleration_ftps2``
    for one decision interval, then brakes at HARDEST_BRAKING_FTPS2 until it matches the leader's speed.

    The gap is a piecewise quadratic in time; its minimum lies at the ends of each phase or where the
    robot's speed crosses the leader's.

    With ``leader_braking_ftps2 > 0`` the leader may instead brake to a stop at that rate: the gap
    once both have stopped (the longitudinal rule of Shalev-Shwartz et al. 2017's RSS) also counts."""
    g, v, a, dt = facts.leader_gap_ft, facts.speed_ftps, acceleration_ftps2, facts.interval_s
    lead = facts.leader_speed_ftps  # may be slightly negative: highway-env's IDM zombies can roll back
    travelled, v1 = advance(v, a, dt, facts.top_speed_ftps)
    gaps = [g, g + lead * dt - travelled]
    if facts.leader_braking_ftps2 > 0.0 and lead > 0.0:
        stopped = g + lead * lead / (2.0 * facts.leader_braking_ftps2)
        gaps.append(stopped - travelled - v1 * v1 / (2.0 * HARDEST_BRAKING_FTPS2))
    if a != 0.0 and (v - lead) * (v1 - lead) < 0.0:  # speeds cross inside the interval
        t = (lead - v) / a
        gaps.append(g + lead * t - (v * t + 0.5 * a * t * t))
    if v1 > lead:
        gaps.append(gaps[1] - (v1 - lead) ** 2 / (2.0 * HARDEST_BRAKING_FTPS2))
    return min(gaps)


def _time_to_cover(distance_ft: float, speed_ftps: float, acceleration_ftps2: float, top_ftps: float) -> float:
    """Seconds to cover ``distance_ft`` from ``speed_ftps`` at constant acceleration, capped at ``top_ftps``."""
    a, v = acceleration_ftps2, speed_ftps
    t_top = (top_ftps - v) / a if a > 0.0 else 0.0
    if v * t_top + 0.5 * a * t_top * t_top >= distance_ft:
        return (-v + (v * v + 2.0 * a * distance_ft) ** 0.5) / a
    covered = v * t_top + 0.5 * a * t_top * t_top
    return t_top + (distance_ft - covered) / max(top_ftps, 1e-9)


def red_light_unavoidable(facts: ShieldFacts, acceleration_ftps2: float) -> bool:
    """After this command, the front can neither stop before a red (or yellow) light's line at the
    hardest braking nor, on yellow, cross it before the light turns red at the hardest acceleration.
    A red light is taken to stay red (the shield is conservative there)."""
    if facts.stop_line_ft is None or facts.light_state not in ("yellow", "red"):
        return False
    dt = facts.interval_s
    travelled, v1 = advance(facts.speed_ftps, acceleration_ftps2, dt, facts.top_speed_ftps)
    left = facts.stop_line_ft - travelled
    if left - v1 * v1 / (2.0 * HARDEST_BRAKING_FTPS2) >= 0.0:
        return False  # it can still stop before the line
    if facts.light_state == "red":
        return True
    if left <= 0.0:  # the front crosses within the interval: legal while the light is still yellow
        return _crossing_time(facts, acceleration_ftps2) > facts.yellow_left_s
    arrive = dt + _time_to_cover(left, v1, HARDEST_ACCELERATION_FTPS2, facts.top_speed_ftps)
    return arrive > facts.yellow_left_s


def _crossing_time(facts: ShieldFacts, acceleration_ftps2: float) -> float:
    """Seconds into the interval at which the front reaches the line (it does, within the interval)."""
    a, v, d = acceleration_ftps2, facts.speed_ftps, facts.stop_line_ft
    if a == 0.0:
        return d / v
    return (-v + (v * v + 2.0 * a * d) ** 0.5) / a


def stop_sign_margin_ft(facts: ShieldFacts, acceleration_ftps2: float) -> tuple[float, float]:
    """(ft the front travels in the interval, ft it would stop short of the stop sign's line braking at
    HARDEST_BRAKING_FTPS2 after it; < 0: past the line)."""
    travelled, v1 = advance(facts.speed_ftps, acceleration_ftps2, facts.interval_s, facts.top_speed_ftps)
    return travelled, facts.stop_sign_ft - travelled - v1 * v1 / (2.0 * HARDEST_BRAKING_FTPS2)


def stop_sign_unavoidable(facts: ShieldFacts, acceleration_ftps2: float) -> bool:
    """The stop at the stop sign ahead is not yet recorded and, after this command, the front can no
    longer stop before the line at the hardest braking (which includes crossing it within the interval)."""
    if facts.stop_sign_ft is None or facts.stop_sign_stopped:
        return False
    return stop_sign_margin_ft(facts, acceleration_ftps2)[1] < 0.0


def cross_gap_unsafe(facts: ShieldFacts, acceleration_ftps2: float) -> bool:
    """After the stop is recorded, the cross gap is not enough and this command moves the front over the
    line, or leaves no stop before it at the hardest braking. Holding (no travel) is always allowed."""
    if facts.stop_sign_ft is None or not facts.stop_sign_stopped or facts.cross_gap_enough:
        return False
    travelled, margin = stop_sign_margin_ft(facts, acceleration_ftps2)
    return travelled > 0.0 and margin < 0.0


def shield_reason(facts: ShieldFacts, acceleration_ftps2: float) -> str | None:
    """Why the shield would refuse this acceleration (a SHIELD_REASONS string), or None."""
    if facts.leader_gap_ft is not None and closest_gap_ft(facts, acceleration_ftps2) < 0.0:
        return REAR_END_UNAVOIDABLE
    if red_light_unavoidable(facts, acceleration_ftps2):
        return RED_LIGHT_UNAVOIDABLE
    if stop_sign_unavoidable(facts, acceleration_ftps2):
        return STOP_SIGN_UNAVOIDABLE
    if cross_gap_unsafe(facts, acceleration_ftps2):
        return CROSS_GAP_UNSAFE
    return None


def shield_command(result: FilterResult, facts: ShieldFacts, accelerations: tuple[float, ...], penalty: float) -> None:
    """Refuse ``result``'s acceleration if it is unsafe: execute the safe acceleration nearest to it
    (ties: the lower) with the longitudinal filter penalty and the reason. When none is safe, the
    hardest braking runs (it limits the harm), refused only if something else was asked for."""
    reason = shield_reason(facts, result.acceleration_ftps2)
    if reason is None:
        return
    wanted = result.acceleration_ftps2
    safe = [a for a in accelerations if shield_reason(facts, a) is None] or [min(accelerations)]
    chosen = min(safe, key=lambda a: (abs(a - wanted), a))
    if chosen == wanted:
        return
    result.acceleration_ftps2 = chosen
    result.reasons.append(reason)
    result.longitudinal_penalty = penalty
