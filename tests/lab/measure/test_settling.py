"""The settling-distance definition on synthetic trajectories with known answers."""

import numpy as np
import pytest

from lab.measure.settling import (
    SettlingCriterion,
    after_settling,
    best_reachable_speed,
    climb_accelerations,
    settling_point,
)

#: the first definition (5 ft/s band, nothing asked after the stretch): the tests below written for it
LENIENT = SettlingCriterion.lenient()


def lap_of(speeds, *, start_ft=0.0, dt=0.5, lap=0):
    """A lap's per-step (distance, speed, lap) for a speed sequence held over dt each."""
    speeds = np.asarray(speeds, dtype=float)
    distance = start_ft + np.cumsum(speeds * dt)
    return distance, speeds, np.full(len(speeds), lap)


def join(*laps):
    return tuple(np.concatenate(parts) for parts in zip(*laps))


def test_best_reachable_speed_for_the_papers_commands():
    # 0.5 s decisions: increments 10, 5, 2.5 ft/s -> lattice 2.5 -> 65 is the highest <= 66.
    assert best_reachable_speed(66, [-20, -10, -5, 0, 5, 10, 20], 0.5) == 65.0
    # 1 s decisions: lattice 5 -> 65 again; 0.2 s: lattice 1 -> 66 exactly.
    assert best_reachable_speed(66, [-20, -10, -5, 0, 5, 10, 20], 1.0) == 65.0
    assert best_reachable_speed(66, [-20, -10, -5, 0, 5, 10, 20], 0.2) == 66.0
    with pytest.raises(ValueError, match="no non-zero acceleration"):
        best_reachable_speed(66, [0], 0.5)


def test_steady_cruise_settles_where_the_band_is_first_entered():
    # Accelerate 0 -> 65 in steps of 10/5 ft/s, then cruise at 65 for 60 steps (1950 ft).
    ramp = [10, 20, 30, 40, 50, 60, 65]
    d, v, lap = lap_of(ramp + [65] * 60)
    result = settling_point(d, v, lap, target_ftps=65, criterion=LENIENT)
    assert result.settled
    assert result.step_index == 5  # 60 ft/s is the first speed within 5 ft/s of 65
    assert result.distance_ft == pytest.approx(d[5])
    assert d[5] == pytest.approx(0.5 * (10 + 20 + 30 + 40 + 50 + 60))


def test_short_exploratory_dips_do_not_unsettle():
    cruise = [65] * 80
    for k in (10, 30, 50):  # one random -20 ft/s^2 move: 55 ft/s for one step, then back
        cruise[k] = 55
    d, v, lap = lap_of([30, 60, *cruise])
    result = settling_point(d, v, lap, target_ftps=65, criterion=LENIENT)
    assert result.step_index == 1


def test_a_late_long_excursion_moves_the_settling_point_past_it():
    # In band from step 0, but a 5-step drop to 40 ft/s (> 3 steps) at step 20: settling is for
    # good, so it only counts from the first in-band step after the drop.
    speeds = [60] + [65] * 19 + [40] * 5 + [65] * 80
    d, v, lap = lap_of(speeds)
    result = settling_point(d, v, lap, target_ftps=65)
    assert result.settled
    assert result.step_index == 25
    assert result.distance_ft == pytest.approx(d[25])


def test_oscillating_outside_the_band_never_settles():
    d, v, lap = lap_of([50, 80] * 100)
    result = settling_point(d, v, lap, target_ftps=65)
    assert not result.settled and result.distance_ft is None and result.step_index is None


def test_the_climb_after_each_lap_reset_is_excused():
    # Lap 0 reaches the band at step 4; laps 1 and 2 restart at 0 ft/s and climb again.
    climb = [10, 20, 30, 45, 60]
    lap0 = lap_of(climb + [65] * 100, lap=0)
    lap1 = lap_of(climb + [65] * 100, start_ft=lap0[0][-1], lap=1)
    lap2 = lap_of(climb + [65] * 100, start_ft=lap1[0][-1], lap=2)
    d, v, lap = join(lap0, lap1, lap2)
    assert settling_point(d, v, lap, target_ftps=65, criterion=LENIENT).step_index == 4


def test_dawdling_after_a_reset_is_not_a_climb():
    # Lap 0 is in band for only 650 ft, so its stretch runs into lap 1, which holds 20 ft/s for
    # 10 decisions before climbing: not rising, so not excused, and lap 0 does not count.
    climb = [10, 20, 30, 45, 60]
    lap0 = lap_of(climb + [65] * 20, lap=0)
    lap1 = lap_of([10] + [20] * 10 + [40, 60] + [65] * 100, start_ft=lap0[0][-1], lap=1)
    d, v, lap = join(lap0, lap1)
    result = settling_point(d, v, lap, target_ftps=65, criterion=LENIENT)
    assert result.step_index == len(lap0[0]) + 12  # lap 1's first in-band step (60 ft/s)


def test_a_finished_lap_that_never_reaches_the_band_excuses_nothing():
    # Lap 0 climbs slowly and never reaches the band; lap 1 climbs and cruises.
    lap0 = lap_of(np.linspace(1, 50, 200), lap=0)
    lap1 = lap_of([20, 40, 60] + [65] * 60, start_ft=lap0[0][-1], lap=1)
    d, v, lap = join(lap0, lap1)
    result = settling_point(d, v, lap, target_ftps=65, criterion=LENIENT)
    assert result.step_index == len(lap0[0]) + 2
    assert result.distance_ft == pytest.approx(lap0[0][-1] + 0.5 * (20 + 40 + 60))


def test_a_streak_cut_short_by_the_end_of_the_run_is_not_settled():
    # In band only for the last 585 ft of the run (< 1000 ft).
    d, v, lap = lap_of([20] * 290 + [65] * 18)
    assert not settling_point(d, v, lap, target_ftps=65).settled


def test_criterion_knobs_change_the_answer_as_documented():
    speeds = [65] * 10 + [57] * 2 + [65] * 60  # 57 is 8 ft/s below: out of a 5 ft/s band
    d, v, lap = lap_of(speeds)
    strict = SettlingCriterion(band_ftps=5, max_excursion_steps=1)
    assert settling_point(d, v, lap, target_ftps=65, criterion=strict).step_index == 12
    assert settling_point(d, v, lap, target_ftps=65).step_index == 0  # 2 steps <= 3 allowed
    loose = SettlingCriterion(band_ftps=10, max_excursion_steps=1)
    assert settling_point(d, v, lap, target_ftps=65, criterion=loose).step_index == 0
    with pytest.raises(ValueError, match="band_ftps must be > 0"):
        SettlingCriterion(band_ftps=0)


def test_climb_acceleration_of_each_lap_from_rest():
    # Lap 0 dawdles: +5 ft/s^2 for 24 decisions reaches 60 ft/s after 12 s (5 ft/s^2); lap 1 climbs
    # at +20 ft/s^2 (10 ft/s a decision): 60 ft/s after 6 decisions = 3 s, 20 ft/s^2; lap 2 holds
    # 0 ft/s for 4 decisions (braking at a standstill) then climbs the same: 60 / 5 s = 12 ft/s^2;
    # lap 3 never reaches 60 ft/s.
    lap0 = lap_of([2.5 * (k + 1) for k in range(24)] + [65] * 5, lap=0)
    lap1 = lap_of([10, 20, 30, 40, 50, 60, 65], start_ft=lap0[0][-1], lap=1)
    lap2 = lap_of([0] * 4 + [10, 20, 30, 40, 50, 60], start_ft=lap1[0][-1], lap=2)
    lap3 = lap_of([10, 20, 30, 40, 50], start_ft=lap2[0][-1], lap=3)
    _d, v, lap = join(lap0, lap1, lap2, lap3)
    climbs = climb_accelerations(v, lap, decision_interval_s=0.5)
    assert climbs[:3] == pytest.approx([5.0, 20.0, 12.0]) and climbs[3] is None
    # Overshooting the threshold counts the speed reached: 0 -> 70 in 3.5 s is 20 ft/s^2.
    _d, v, lap = lap_of([10, 20, 30, 40, 50, 60, 70])
    assert climb_accelerations(v, lap, decision_interval_s=0.5, climb_to_ftps=65)[0] == pytest.approx(20.0)
    with pytest.raises(ValueError, match="decision_interval_s"):
        climb_accelerations(v, lap, decision_interval_s=0)


def test_after_settling_share_near_the_limit_and_overshoot():
    # From step 3: 65, 67.5, 60, 65 (3 of 4 within 2.5 ft/s of 66), then a reset whose climb
    # (10..50) is left out, then 65, 90: 4 of 6 cruising steps near the limit, 90 > 66 + 20.
    lap0 = lap_of([20, 40, 60, 65, 67.5, 60, 65], lap=0)
    lap1 = lap_of([10, 30, 50, 65, 90], start_ft=lap0[0][-1], lap=1)
    _d, v, lap = join(lap0, lap1)
    result = after_settling(v, lap, 3, speed_limit_ftps=66)
    assert result.share_near_limit == pytest.approx(4 / 6)
    assert result.max_speed_ftps == 90 and result.exceeded
    calm = after_settling(v[:-1], lap[:-1], 3, speed_limit_ftps=66)
    assert calm.share_near_limit == pytest.approx(4 / 5) and not calm.exceeded
    with pytest.raises(ValueError, match="not a step of the run"):
        after_settling(v, lap, len(v), speed_limit_ftps=66)


def test_steady_cruise_at_60_is_settled_only_under_the_lenient_band():
    # Issue 15: a run "settled" at 544 ft while holding 60 ft/s, 6 ft/s under the limit. 60 is
    # within 5 ft/s of v* = 65 but not within 2.5.
    d, v, lap = lap_of([10, 20, 30, 40, 50, 60] + [60] * 200)
    assert settling_point(d, v, lap, target_ftps=65, criterion=LENIENT).step_index == 5
    assert not settling_point(d, v, lap, target_ftps=65).settled
    # Once it moves up to 65 and holds it, it settles there (62.5 and 67.5 are in band too).
    d, v, lap = lap_of([10, 20, 30, 40, 50, 60] + [60] * 40 + [62.5, 65, 67.5, 65] * 30)
    assert settling_point(d, v, lap, target_ftps=65).step_index == 46


def test_a_post_settling_excursion_to_115_moves_the_settling_point_past_it():
    # Issue 15 (Figure 4, seed 0): "settles", holds 65 for 2000 ft, later climbs to 115 ft/s, then
    # comes back to 65 and holds it to the end.
    climb = [10, 20, 30, 40, 50, 60, 65]
    excursion = [75, 85, 95, 105, 115, 115, 105, 95, 85, 75]
    speeds = climb + [65] * 62 + excursion + [65] * 80
    d, v, lap = lap_of(speeds)
    lenient = settling_point(d, v, lap, target_ftps=65, criterion=LENIENT)
    assert lenient.step_index == 5  # 60 ft/s: the first step within 5 ft/s, and 2000 ft in band follow
    strict = settling_point(d, v, lap, target_ftps=65)
    back = len(climb) + 62 + len(excursion)
    assert strict.settled and strict.step_index == back
    # Only the speeding check catches it here (the 10-step excursion covers 475 ft < 1000 ft):
    no_overshoot = SettlingCriterion(max_overshoot_ftps=None)
    assert settling_point(d, v, lap, target_ftps=65, criterion=no_overshoot).step_index == 6
    # A run that ends in such an excursion never settles; 85 ft/s (= v* + 20) is allowed.
    d, v, lap = lap_of(climb + [65] * 62 + [75, 85, 95, 105, 115] * 2)
    assert not settling_point(d, v, lap, target_ftps=65).settled
    d, v, lap = lap_of(climb + [65] * 62 + [75, 85, 75, 65] + [65] * 40)
    assert settling_point(d, v, lap, target_ftps=65).step_index == 6


def test_leaving_the_band_for_good_is_not_settled():
    # In band for 1500 ft, then a steady 50 ft/s to the end: the lenient definition settles at the
    # start, the new one never (a 2000 ft departure > 1000 ft), unless max_departure_ft is off.
    d, v, lap = lap_of([20, 40, 60] + [65] * 46 + [50] * 80)
    assert settling_point(d, v, lap, target_ftps=65, criterion=LENIENT).step_index == 2
    assert not settling_point(d, v, lap, target_ftps=65).settled
    off = SettlingCriterion(max_departure_ft=None)
    assert settling_point(d, v, lap, target_ftps=65, criterion=off).step_index == 3
    # After the stretch, a departure of 40 steps at 50 ft/s (1000 ft) that comes back is tolerated;
    # one of 41 steps (1025 ft) is leaving: the settling point moves past it.
    for steps, expected in ((40, 3), (41, 3 + 46 + 41)):
        d, v, lap = lap_of([20, 40, 60] + [65] * 46 + [50] * steps + [65] * 40)
        assert settling_point(d, v, lap, target_ftps=65).step_index == expected
    # A lap reset's climb is not a departure, however long the lap's climb.
    lap0 = lap_of([20, 40, 60] + [65] * 60, lap=0)
    lap1 = lap_of([2.5 * (k + 1) for k in range(25)] + [65] * 60, start_ft=lap0[0][-1], lap=1)
    d, v, lap = join(lap0, lap1)
    assert settling_point(d, v, lap, target_ftps=65).step_index == 3


def test_new_knobs_reject_bad_values():
    with pytest.raises(ValueError, match="max_overshoot_ftps must be >= 0 or None"):
        SettlingCriterion(max_overshoot_ftps=-1)
    with pytest.raises(ValueError, match="max_departure_ft must be >= 0 or None"):
        SettlingCriterion(max_departure_ft=-5)
    assert SettlingCriterion.lenient() == SettlingCriterion(5.0, 1000.0, 3, None, None, None)
    with pytest.raises(ValueError, match="max_mean_offset_ftps must be >= 0 or None"):
        SettlingCriterion(max_mean_offset_ftps=-0.5)


def test_alternating_just_under_the_band_is_not_settled_about_the_optimal_speed():
    # Figure 4, seed 1: 60 and 62.5 ft/s in turn, one step in band and one out (allowed as an
    # excursion), mean 61.25 ft/s, ~5 under the limit. Not settled; 62.5 and 65 in turn is.
    climb = [10, 20, 30, 40, 50]
    d, v, lap = lap_of(climb + [60, 62.5] * 60)
    assert settling_point(d, v, lap, target_ftps=65, criterion=SettlingCriterion(max_mean_offset_ftps=None)).settled
    assert not settling_point(d, v, lap, target_ftps=65).settled
    d, v, lap = lap_of(climb + [60, 62.5] * 30 + [62.5, 65] * 40)
    # It settles once the 1000 ft stretch (32 steps) is mostly 62.5/65: mean 62.6 at step 48.
    result = settling_point(d, v, lap, target_ftps=65)
    assert result.step_index == 48
    stretch = v[48 : int(np.searchsorted(d, d[48] + 1000)) + 1]
    assert abs(stretch.mean() - 65) <= 2.5 < abs(v[47 : int(np.searchsorted(d, d[47] + 1000)) + 1].mean() - 65)
    # A wide band with the mean check still refuses steady cruising at 60 ft/s.
    d, v, lap = lap_of(climb + [60] * 100)
    wide = SettlingCriterion(band_ftps=5.0)
    assert not settling_point(d, v, lap, target_ftps=65, criterion=wide).settled
