"""A street step's work is bounded: the rule queries bisect the street's features instead of scanning
them, and the config refuses a street whose vehicles x frames x features (a request's frames counted)
would make a step slow. Counts, not timings: the machine is shared."""

from __future__ import annotations

import gymnasium as gym
import pytest

import envs  # noqa: F401
from envs.street.config import MAX_RULE_CHECKS_PER_STEP


def feature_pairs(n: int) -> list[dict]:
    """``n`` features 1 ft apart: a speed sign, a stop sign, alternately, each after a 1 ft straight."""
    pairs = []
    for i in range(n):
        pairs.append({"type": "straight", "length_ft": 1})
        pairs.append({"type": "speed_sign", "speed_limit_ftps": 40} if i % 2 else {"type": "stop_sign"})
    return pairs


def crowded_street(features: int, *, frequency: int = 1000, **extra) -> dict:
    """44 zombies (the most the pair bound allows at 1000 frames a decision) behind ``features`` features."""
    return {
        "road": {"segments": [{"type": "straight", "length_ft": 890}, *feature_pairs(features)]},
        "traffic": None,
        "zombies": {"count": 44, "first_position_ft": 30, "spacing_ft": 20},
        "simulation_frequency": frequency,
        "policy_frequency": 1,
        **extra,
    }


def error_of(env_id: str, config: dict) -> str:
    with pytest.raises(ValueError) as caught:
        gym.make(env_id, config=config)
    message = str(caught.value)
    assert "\n" not in message
    return message


@pytest.mark.parametrize("env_id", ["pharos-street-v0", "pharos-street-v1"])
def test_a_street_over_the_rule_check_bound_is_refused_naming_the_key(env_id):
    assert 45 * 1000 * (1 + 110) <= MAX_RULE_CHECKS_PER_STEP < 45 * 1000 * (1 + 112)
    gym.make(env_id, config=crowded_street(110)).close()  # at the bound: accepted
    assert error_of(env_id, crowded_street(112)) == (
        "road.segments has 112 limit changes, stop lines and bends: with 45 vehicles at 1000 physics frames "
        "per decision that makes 5,085,000 rule checks per step, more than 5,000,000 (MAX_RULE_CHECKS_PER_STEP); use fewer "
        "segments, vehicles or frames"
    )


def test_a_generated_street_is_bounded_by_its_most_blocks():
    config = {
        "traffic": None,
        "zombies": {"count": 44, "first_position_ft": 30, "spacing_ft": 20},
        "simulation_frequency": 1000,
        "policy_frequency": 1,
        "segment_length_ft": 10_000,
        "road": {"generate": {"blocks": [1, 200], "straight_length_ft": [1.0, 1.0]}},
    }
    assert error_of("pharos-street-v0", config) == (
        "road.generate.blocks gives up to 200 limit changes, stop lines and bends: with 45 vehicles at 1000 physics "
        "frames per decision that makes 9,045,000 rule checks per step, more than 5,000,000 (MAX_RULE_CHECKS_PER_STEP); use "
        "fewer segments, vehicles or frames"
    )


def test_a_request_s_simulated_time_counts_in_both_bounds():
    # 1 frame per decision, but a request simulates 2 s = 2000 frames: 990 pairs x 2000 > 1e6
    config = crowded_street(0, active_perception={"request_time_s": 2.0})
    config["policy_frequency"] = 1000
    assert error_of("pharos-street-active-v0", config) == (
        "zombies.count: 44 zombies at 2000 physics frames per request (active_perception.request_time_s) make "
        "1,980,000 vehicle-pair updates per step, more than 1,000,000 (about 2 s); use fewer zombies or fewer "
        "frames per decision"
    )
    # within the pair bound (10 zombies), the request's 1000 frames x 11 vehicles x 500 features is over
    config = crowded_street(500, active_perception={"request_time_s": 1.0})
    config.update(
        policy_frequency=1000,
        segment_length_ft=20_000,
        zombies={"count": 10, "first_position_ft": 30, "spacing_ft": 20},
    )
    assert error_of("pharos-street-active-v0", config) == (
        "road.segments has 500 limit changes, stop lines and bends: with 11 vehicles at 1000 physics frames per "
        "request (active_perception.request_time_s) that makes 5,511,000 rule checks per step, more than "
        "5,000,000 (MAX_RULE_CHECKS_PER_STEP); use fewer segments, vehicles or frames"
    )


class CountingList(list):
    """A list that counts the elements read from it, by index or by iteration."""

    reads = 0

    def __getitem__(self, index):
        item = super().__getitem__(index)
        CountingList.reads += len(item) if isinstance(index, slice) else 1
        return item

    def __iter__(self):
        for item in super().__iter__():
            CountingList.reads += 1
            yield item


FEATURE_LISTS = ("limit_starts_ft", "limits_ftps", "stop_lines", "bends", "_line_fts", "_bend_ends_ft")


def feature_reads(env_id: str, features: int, steps: int = 4) -> tuple[int, list]:
    """Elements of the street's feature lists read in ``steps`` steps, and the robot's and zombies' positions."""
    config = {
        "road": {
            "segments": [
                {"type": "straight", "length_ft": 300},
                *feature_pairs(10),
                {"type": "straight", "length_ft": 1500},  # the rest beyond every vehicle's lookahead
                *feature_pairs(features - 10),
            ]
        },
        "traffic": None,
        "zombies": {"count": 5, "first_position_ft": 30, "spacing_ft": 40},
        "simulation_frequency": 20,
        "segment_length_ft": 30_000,
    }
    env = gym.make(env_id, config=config)
    env.reset(seed=3)
    street = env.unwrapped.street
    for name in FEATURE_LISTS:
        if hasattr(street, name):
            setattr(street, name, CountingList(getattr(street, name)))
    CountingList.reads = 0
    for _ in range(steps):
        env.step(5)
    reads = CountingList.reads
    positions = [float(v.position[0]) for v in env.unwrapped.road.vehicles]
    env.close()
    return reads, positions


@pytest.mark.parametrize("env_id", ["pharos-street-v0", "pharos-street-v1"])
def test_the_work_per_step_does_not_grow_with_the_features_beyond_the_lookahead(env_id):
    small, small_positions = feature_reads(env_id, 10)
    large, large_positions = feature_reads(env_id, 990)
    assert small_positions == large_positions  # the far features change nothing this early
    assert small > 0
    # each query bisects (about log2(990) = 10 reads more than on the small street), never scans:
    # a scan read every one of the 990 limit starts and stop lines per vehicle per frame (~100x small)
    assert large < 3 * small  # 9,920 against 5,568 here; scanning read 201,132
