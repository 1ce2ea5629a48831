"""The paper's Figures 4 and 5 reconstructed from their descriptions: the traces obey the rules they
are built from, and both settling definitions give the answers those rules imply."""

import numpy as np

from lab.experiments.paper_traces import SCENARIOS, _toward, arrival_ft, first_climb_for, reconstruct, trace
from lab.measure.settling import SettlingCriterion, climb_accelerations, settling_point


def _settles(columns, criterion):
    return settling_point(
        columns["cumulative_distance_ft"], columns["speed_ftps"], columns["lap"], target_ftps=65.0, criterion=criterion
    )


def test_the_move_back_towards_the_optimal_speed_never_passes_it():
    assert [_toward(v, 65.0) for v in (75.0, 72.5, 67.5, 65.0, 62.5, 57.5, 0.0)] == [
        -10.0,
        -5.0,
        -2.5,
        0.0,
        2.5,
        5.0,
        10.0,
    ]


def test_climbs_after_a_reset_are_the_papers_15_ftps2_and_the_first_arrival_is_where_asked():
    columns = trace(first_climb_for(3436.0))
    assert abs(arrival_ft(columns) - 3436.0) <= 65.0 * 0.5  # within one decision's distance
    climbs = climb_accelerations(columns["speed_ftps"], columns["lap"], decision_interval_s=0.5)
    # the first lap climbs slowly; every lap after it: 10, 15, 25, ..., 55, 60 ft/s in 8 decisions = 15 ft/s^2
    assert climbs[0] is None or climbs[0] < 1.0
    assert climbs[1:] == [15.0] * 7
    assert len(set(columns["lap"])) == 8 and np.all(np.diff(columns["cumulative_distance_ft"]) >= 0)


def test_both_definitions_settle_where_the_slow_first_climb_enters_their_band():
    columns = trace(first_climb_for(3436.0))  # no random moves: 65 ft/s once there, and the climbs
    distance, speed = columns["cumulative_distance_ft"], columns["speed_ftps"]
    strict, lenient = _settles(columns, SettlingCriterion()), _settles(columns, SettlingCriterion.lenient())
    assert strict.distance_ft == distance[np.argmax(speed >= 62.5)]  # the strict band is 62.5 .. 67.5
    assert lenient.distance_ft == distance[np.argmax(speed >= 60.0)]  # the lenient band is 60 .. 70
    assert lenient.distance_ft < strict.distance_ft < arrival_ft(columns)


def test_a_later_excursion_to_95_moves_only_the_strict_settling_point_past_it():
    rate = first_climb_for(3436.0)
    plain, speeding = trace(rate), trace(rate, SCENARIOS[2])
    speed, lap = speeding["speed_ftps"], speeding["lap"]
    assert speed.max() == 95.0 and set(lap[speed > 85.0]) == {5}
    last_over = int(np.flatnonzero(speed > 85.0)[-1])
    back = last_over + 1 + int(np.argmax(np.abs(speed[last_over + 1 :] - 65.0) <= 2.5))
    assert _settles(speeding, SettlingCriterion()).distance_ft == speeding["cumulative_distance_ft"][back]
    lenient = SettlingCriterion.lenient()
    assert _settles(speeding, lenient).distance_ft == _settles(plain, lenient).distance_ft


def test_reconstruction_is_seeded_and_reports_every_scenario_for_both_conditions():
    first, again = reconstruct(seeds=3), reconstruct(seeds=3)
    assert first == again
    assert [(r["condition"], r["scenario"]) for r in first["rows"]] == [
        (c, s.name) for c in ("without bias", "with bias") for s in SCENARIOS
    ]
    described = first["rows"][3]
    assert described["strict"]["settled"] == 3 and described["lenient"]["mean_ft"] < described["strict"]["mean_ft"]
