import numpy as np
import pytest

from lab.measure.statistics import (
    bootstrap_ci,
    comparison_rliable,
    iqm,
    paired_relative_reduction,
    probability_of_improvement,
    probability_of_improvement_ci,
    stratified_bootstrap_ci,
)


def test_bootstrap_interval_brackets_the_mean_and_narrows_with_more_data():
    rng = np.random.default_rng(0)
    small = rng.normal(100, 10, size=10)
    large = rng.normal(100, 10, size=1000)
    lo_s, hi_s = bootstrap_ci(small, np.random.default_rng(1))
    lo_l, hi_l = bootstrap_ci(large, np.random.default_rng(1))
    assert lo_s < small.mean() < hi_s
    assert lo_l < large.mean() < hi_l
    assert (hi_l - lo_l) < (hi_s - lo_s) / 5
    # Standard error of the mean of 1000 draws with sd 10 is ~0.32: the 95% width is ~1.24.
    assert hi_l - lo_l == pytest.approx(3.92 * 10 / np.sqrt(1000), rel=0.15)


def test_same_generator_seed_same_interval():
    values = [1.0, 5.0, 2.0, 8.0]
    assert bootstrap_ci(values, np.random.default_rng(7)) == bootstrap_ci(values, np.random.default_rng(7))
    assert all(np.isnan(bootstrap_ci([3.0], np.random.default_rng(0))))


def test_paired_reduction_point_and_interval():
    base = np.array([5000.0, 4800, 5200, 4900, 5100])
    treat = base * 0.7
    point, (lo, hi) = paired_relative_reduction(base, treat, np.random.default_rng(0))
    assert point == pytest.approx(0.3)
    assert lo == pytest.approx(0.3) and hi == pytest.approx(0.3)  # every pair is exactly -30%
    with pytest.raises(ValueError, match="pair up"):
        paired_relative_reduction([1, 2], [1], np.random.default_rng(0))


# --- rliable's aggregate figures (lab/measure/statistics.py implements rliable's definitions) ------------------------


def test_iqm_is_the_mean_of_the_middle_half_as_scipys_trim_mean():
    assert iqm([8, 1, 7, 2, 6, 3, 5, 4]) == 4.5  # mean of 3, 4, 5, 6
    # n = 10: int(2.5) = 2 cut at each end, the mean of the middle 6 (scipy.stats.trim_mean(x, 0.25)).
    assert iqm([100, 0, 1, 2, 3, 4, 5, 6, 7, -100]) == 3.5
    assert iqm([[1, 2], [3, 4]]) == 2.5  # runs x tasks: over all scores


def test_stratified_bootstrap_resamples_runs_within_each_task():
    # Task 0 always scores 0, task 1 always 1: every stratified resample has mean 0.5 exactly; mixing tasks would not.
    scores = np.array([[0.0, 1.0]] * 6)
    low, high = stratified_bootstrap_ci(scores, np.random.default_rng(0), statistic=np.mean, resamples=500)
    assert (low, high) == (0.5, 0.5)
    low, high = stratified_bootstrap_ci([1, 2, 3, 4, 5, 6, 7, 8], np.random.default_rng(0), resamples=2000)
    assert low < 4.5 < high and 1 <= low and high <= 8
    assert np.isnan(stratified_bootstrap_ci([3.0], np.random.default_rng(0))[0])


def test_probability_of_improvement_is_the_mann_whitney_statistic():
    assert probability_of_improvement([3, 4], [1, 2]) == 1.0
    assert probability_of_improvement([3, 4], [1, 2], lower_is_better=True) == 0.0
    # Lower is better: (1<2) + (1<3) + (3 vs 3 ties: 1/2) + (3>2: 0) over 4 pairs.
    assert probability_of_improvement([1, 3], [2, 3], lower_is_better=True) == 0.625
    low, high = probability_of_improvement_ci([1, 2, 3], [4, 5, 6], np.random.default_rng(0), lower_is_better=True)
    assert (low, high) == (1.0, 1.0)


def test_comparison_rliable_counts_never_at_the_budget_and_pairs_icarus_with_sb3_methods():
    rows = [
        {"method": m, "steps_to_good": s, "final_lap_time_s": lap}
        for m, s, lap in [
            ("icarus", 1000.0, 56.5),
            ("icarus", 1500.0, 56.5),
            ("dqn", None, None),
            ("dqn", 9000.0, 60.0),
            ("rule_based", 500.0, 56.0),
            ("rule_based", 500.0, 56.0),
        ]
    ]
    part = comparison_rliable(
        rows, ["icarus", "dqn", "rule_based"], budget=20000, lap_limit=300.0, rng=np.random.default_rng(0)
    )
    assert part["iqm"]["steps_to_good"]["dqn"]["iqm"] == (20000 + 9000) / 2
    assert part["iqm"]["final_lap_time_s"]["dqn"]["iqm"] == (300 + 60) / 2
    assert list(part["probability_of_improvement"]["steps_to_good"]) == ["icarus>dqn"]
    assert part["probability_of_improvement"]["steps_to_good"]["icarus>dqn"]["p"] == 1.0
