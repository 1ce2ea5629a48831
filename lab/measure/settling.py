"""When did the robot settle at the optimal speed? A precise version of the paper's measure.

Section 4 reports "the average distance travelled before settling at the optimal speed" (4897 ft
without bias, 3436 ft with it) but does not define "settled". The paper also says why the speed
never sits exactly at the limit: the control is coarse and 10% of the moves are random. The
definition here allows for both:

* **Optimal speed** ``v*``: the highest speed the coarse control can reach without exceeding
  the limit. From rest, every reachable speed is a multiple of ``g = gcd(|a_i| * dt)`` over the
  commands ``a_i`` and the decision interval ``dt``; ``v* = floor(limit / g) * g``
  (65 ft/s for the paper's commands, a 66 ft/s limit and 0.5 s decisions).
* **In band**: ``|speed - v*| <= band_ftps`` (default 2.5 ft/s, one 5 ft/s^2 command held for
  0.5 s: 62.5, 65 and 67.5 ft/s for the paper's task, so steady cruising 5 ft/s under the limit,
  at 60 ft/s, is *not* settled; the first definition's 5 ft/s band admitted it).
* **Settled at distance D**: ``D`` is the first in-band step from which the speed stays in band
  over the next ``min_stretch_ft`` of road (default 1000 ft: about 31 decisions at 65 ft/s, in
  which the 10% exploration makes about three random moves, so the stretch shows the agent
  recovering from them), except for

  - short excursions: at most ``max_excursion_steps`` consecutive out-of-band decisions
    (default 3: an exploratory move and the one or two moves that undo it), and
  - the climb after a lap reset: the paper's task restarts at 0 ft/s every 3500 ft, so the
    decisions of a lap before it first reaches the band are excused while the speed is rising
    (a lap that ends without ever reaching the band excuses nothing).

  The run must reach ``D + min_stretch_ft``; a streak cut short by the end of the run does not
  count. **About** the optimal speed: the stretch's mean speed (the climbs after resets left out)
  is within ``max_mean_offset_ftps`` of ``v*`` (default 2.5 ft/s), so alternating 60 and 62.5 ft/s,
  one step in band and one out (mean 61.25, ~5 ft/s under the limit), is not settled, nor is
  steady cruising at 60 ft/s with a wider band.
* **For good** (the paper: once at the limit "it oscillates about that speed"): a run that later
  leaves the band is not settled before it left. After ``D``, for the rest of the run,

  - the speed never exceeds ``v* + max_overshoot_ftps`` (default 20 ft/s: 85 ft/s is two +20
    ft/s^2 moves above ``v*``, more than one exploratory move and its correction; a run that
    "settles" and later speeds at 90 or 115 ft/s settles only after its last such speeding), and
  - no departure from the band (consecutive out-of-band decisions, the climbs above excused)
    covers more than ``max_departure_ft`` of road (default 1000 ft, the stretch: a run that drops
    to a steady 50 ft/s, or leaves the band at the end of the run for that long, was not settled).

  ``None`` turns any of these three checks off; ``SettlingCriterion.lenient()`` (5 ft/s band, all off) is the
  first definition, kept for comparison (``configs/reproduce_lenient.yaml``).

``D`` is the robot's cumulative distance over the run (the x axis of Figures 4 and 5). A run
that never settles reports ``settled=False`` and counts as such in every table.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np


@dataclass(frozen=True)
class SettlingCriterion:
    """The knobs of the definition above, with the defaults it states.

    ``SettlingCriterion.lenient()`` is the first definition (issue 15 found it too lenient: a 5 ft/s
    band admits steady cruising at 60 ft/s, and a run could "settle" and later speed at 115 ft/s)."""

    band_ftps: float = 2.5
    min_stretch_ft: float = 1000.0
    max_excursion_steps: int = 3
    max_overshoot_ftps: float | None = 20.0
    max_departure_ft: float | None = 1000.0
    max_mean_offset_ftps: float | None = 2.5

    def __post_init__(self) -> None:
        if not self.band_ftps > 0:
            raise ValueError(f"band_ftps must be > 0, got {self.band_ftps}")
        if not self.min_stretch_ft > 0:
            raise ValueError(f"min_stretch_ft must be > 0, got {self.min_stretch_ft}")
        if self.max_excursion_steps < 0:
            raise ValueError(f"max_excursion_steps must be >= 0, got {self.max_excursion_steps}")
        if self.max_overshoot_ftps is not None and not self.max_overshoot_ftps >= 0:
            raise ValueError(f"max_overshoot_ftps must be >= 0 or None, got {self.max_overshoot_ftps}")
        if self.max_departure_ft is not None and not self.max_departure_ft >= 0:
            raise ValueError(f"max_departure_ft must be >= 0 or None, got {self.max_departure_ft}")
        if self.max_mean_offset_ftps is not None and not self.max_mean_offset_ftps >= 0:
            raise ValueError(f"max_mean_offset_ftps must be >= 0 or None, got {self.max_mean_offset_ftps}")

    @classmethod
    def lenient(cls) -> SettlingCriterion:
        """The first definition: a 5 ft/s band, a 1000 ft stretch, nothing asked of the rest of the run."""
        return cls(band_ftps=5.0, max_overshoot_ftps=None, max_departure_ft=None, max_mean_offset_ftps=None)


@dataclass(frozen=True)
class Settling:
    settled: bool
    distance_ft: float | None
    step_index: int | None


def best_reachable_speed(
    speed_limit_ftps: float, accelerations_ftps2: Sequence[float], decision_interval_s: float
) -> float:
    """The highest multiple of the speed lattice step at or below the limit (see module docstring)."""
    increments = [
        Fraction(a).limit_denominator(1000) * Fraction(decision_interval_s).limit_denominator(1000)
        for a in accelerations_ftps2
        if a
    ]
    if not increments:
        raise ValueError("no non-zero acceleration: no speed other than 0 is reachable")
    step = abs(increments[0])
    for inc in increments[1:]:
        step = _fraction_gcd(step, abs(inc))
    return float(math.floor(Fraction(speed_limit_ftps).limit_denominator(1000) / step) * step)


def _fraction_gcd(a: Fraction, b: Fraction) -> Fraction:
    denominator = a.denominator * b.denominator // math.gcd(a.denominator, b.denominator)
    return Fraction(math.gcd(int(a * denominator), int(b * denominator)), denominator)


def settling_point(
    distance_ft: Sequence[float],
    speed_ftps: Sequence[float],
    lap: Sequence[int],
    *,
    target_ftps: float,
    criterion: SettlingCriterion = SettlingCriterion(),
) -> Settling:
    """Apply the definition to one run's trajectory (per-step arrays, in step order)."""
    distance = np.asarray(distance_ft, dtype=float)
    speed = np.asarray(speed_ftps, dtype=float)
    laps = np.asarray(lap)
    if not (len(distance) == len(speed) == len(laps)):
        raise ValueError("distance, speed and lap must have the same length")
    n = len(distance)
    in_band = np.abs(speed - target_ftps) <= criterion.band_ftps
    excused = np.zeros(n, dtype=bool)
    boundaries = np.flatnonzero(np.diff(laps)) + 1
    for start, stop in zip(np.r_[0, boundaries], np.r_[boundaries, n], strict=True):
        reached = np.flatnonzero(in_band[start:stop])
        finished = stop < n
        if len(reached) == 0 and finished:
            continue  # a whole lap without reaching the band: nothing excused
        climb_end = start + (reached[0] if len(reached) else stop - start)
        previous = np.r_[0.0, speed[start : climb_end - 1]] if climb_end > start else np.array([])
        excused[start:climb_end] = speed[start:climb_end] > previous
    violation = np.zeros(n, dtype=bool)
    run = 0
    for k in range(n):
        run = 0 if (in_band[k] or excused[k]) else run + 1
        violation[k] = run > criterion.max_excursion_steps
    violations_before = np.r_[0, np.cumsum(violation)]  # violations in steps [0, k) at index k
    earliest = _first_step_after_leaving(distance, speed, in_band | excused, target_ftps, criterion)
    counted = ~excused  # the stretch's mean speed leaves the climbs after resets out
    speed_sum = np.r_[0.0, np.cumsum(np.where(counted, speed, 0.0))]
    count = np.r_[0, np.cumsum(counted)]
    for k in np.flatnonzero(in_band[earliest:]) + earliest:
        end = int(np.searchsorted(distance, distance[k] + criterion.min_stretch_ft))
        if end >= n:
            break
        if violations_before[end + 1] != violations_before[k]:
            continue
        if criterion.max_mean_offset_ftps is not None:
            mean = (speed_sum[end + 1] - speed_sum[k]) / max(1, count[end + 1] - count[k])
            if abs(mean - target_ftps) > criterion.max_mean_offset_ftps:
                continue
        return Settling(True, float(distance[k]), int(k))
    return Settling(False, None, None)


def _first_step_after_leaving(
    distance: np.ndarray, speed: np.ndarray, ok: np.ndarray, target_ftps: float, criterion: SettlingCriterion
) -> int:
    """The first step after the run's last speeding above ``v* + max_overshoot_ftps`` and after its
    last departure (a streak of not-``ok`` steps) longer than ``max_departure_ft``: no settling
    point can come before it (0 with both checks off)."""
    earliest = 0
    if criterion.max_overshoot_ftps is not None:
        over = np.flatnonzero(speed > target_ftps + criterion.max_overshoot_ftps)
        if len(over):
            earliest = int(over[-1]) + 1
    if criterion.max_departure_ft is not None:
        bad = np.r_[False, ~ok, False].astype(np.int8)
        starts = np.flatnonzero(np.diff(bad) == 1)
        stops = np.flatnonzero(np.diff(bad) == -1)  # exclusive
        for a, b in zip(starts, stops, strict=True):
            before = distance[a - 1] if a > 0 else 0.0
            if distance[b - 1] - before > criterion.max_departure_ft:
                earliest = max(earliest, int(b))
    return earliest


# --- The paper's qualitative claims about the same trajectories (section 3) ------------------------
#
# "after having the robot's speed reset to zero, Icarus directs the robot to accelerate quite rapidly
# over the range of speeds that it has previously covered (... the average acceleration is in the
# region of 15 ft/s^2)" and "once the robot reaches the speed limit it oscillates about that speed".

#: the climb from rest is measured up to this speed: the bottom of the paper's plotted plateau, below
#: every speed a settled run holds (chosen here; the paper reads its 15 ft/s^2 "from the graphs")
CLIMB_TO_FTPS = 60.0
#: "about the limit": within one 5 ft/s^2 command held for 0.5 s of it (65 and 67.5 ft/s for 66)
NEAR_LIMIT_FTPS = 2.5
#: "exceeds the limit" after settling: by more than two +20 ft/s^2 moves' worth (86 ft/s for 66)
OVERSHOOT_FTPS = 20.0


def climb_accelerations(
    speed_ftps: Sequence[float],
    lap: Sequence[int],
    *,
    decision_interval_s: float,
    climb_to_ftps: float = CLIMB_TO_FTPS,
) -> list[float | None]:
    """Per lap, the mean acceleration of its climb from rest: ``v / t`` at the first step whose speed
    reaches ``climb_to_ftps`` (``t`` = decisions so far in the lap x the decision interval; every lap
    starts at 0 ft/s and row ``j`` of a lap is the speed after ``j + 1`` decisions). ``None`` for a
    lap that never gets there. Index 0 is the first lap, 1 the climb after the first reset, ..."""
    speed = np.asarray(speed_ftps, dtype=float)
    laps = np.asarray(lap)
    if len(speed) != len(laps):
        raise ValueError("speed and lap must have the same length")
    if not decision_interval_s > 0:
        raise ValueError(f"decision_interval_s must be > 0, got {decision_interval_s}")
    out: list[float | None] = []
    boundaries = np.flatnonzero(np.diff(laps)) + 1
    for start, stop in zip(np.r_[0, boundaries], np.r_[boundaries, len(speed)], strict=True):
        reached = np.flatnonzero(speed[start:stop] >= climb_to_ftps)
        if len(reached) == 0:
            out.append(None)
        else:
            j = int(reached[0])
            out.append(float(speed[start + j] / ((j + 1) * decision_interval_s)))
    return out


@dataclass(frozen=True)
class AfterSettling:
    """How the speed behaves from the settling step to the end of the run."""

    #: share of the cruising steps (each lap's climb from rest to ``climb_to_ftps`` left out) within
    #: ``near_ftps`` of the limit; NaN if there are none
    share_near_limit: float
    #: the highest speed after settling
    max_speed_ftps: float
    #: some step after settling is more than ``overshoot_ftps`` above the limit
    exceeded: bool


def after_settling(
    speed_ftps: Sequence[float],
    lap: Sequence[int],
    settle_index: int,
    *,
    speed_limit_ftps: float,
    near_ftps: float = NEAR_LIMIT_FTPS,
    overshoot_ftps: float = OVERSHOOT_FTPS,
    climb_to_ftps: float = CLIMB_TO_FTPS,
) -> AfterSettling:
    """The paper's "oscillates about that speed", measured from step ``settle_index`` on."""
    speed = np.asarray(speed_ftps, dtype=float)
    laps = np.asarray(lap)
    n = len(speed)
    if not 0 <= settle_index < n:
        raise ValueError(f"settle_index {settle_index} is not a step of the run (0..{n - 1})")
    climbing = np.zeros(n, dtype=bool)
    boundaries = np.flatnonzero(np.diff(laps)) + 1
    for start, stop in zip(np.r_[0, boundaries], np.r_[boundaries, n], strict=True):
        reached = np.flatnonzero(speed[start:stop] >= climb_to_ftps)
        climbing[start : start + (int(reached[0]) if len(reached) else stop - start)] = True
    after = np.arange(n) >= settle_index
    cruise = after & ~climbing
    near = np.abs(speed - speed_limit_ftps) <= near_ftps
    share = float(near[cruise].mean()) if cruise.any() else float("nan")
    top = float(speed[after].max())
    return AfterSettling(share, top, bool(top > speed_limit_ftps + overshoot_ftps))
