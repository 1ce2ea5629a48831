"""pharos-street-v0's bad roads: one-line ValueErrors naming the segment (from 0) and the key."""

from __future__ import annotations

import gymnasium as gym
import pytest

import envs  # noqa: F401


def error_of(config) -> str:
    with pytest.raises(ValueError) as caught:
        gym.make("pharos-street-v0", config=config)
    message = str(caught.value)
    assert "\n" not in message
    return message


def road(*segments):
    return {"road": {"segments": list(segments)}}


STRAIGHT = {"type": "straight", "length_ft": 100}


@pytest.mark.parametrize(
    ("config", "message"),
    [
        (
            road({"type": "straight", "length_ft": -100}),
            "road segment 0 (straight): config key 'length_ft' must be > 0 and <= 100000, got -100",
        ),
        (
            road(STRAIGHT, {"type": "bend", "radius_ft": 5, "angle_deg": 30}),
            "road segment 1 (bend): config key 'radius_ft' must be >= 30 and <= 100000, got 5",
        ),
        (
            road(STRAIGHT, {"type": "signal", "yellow_s": 0}),
            "road segment 1 (signal): config key 'yellow_s' must be > 0 and <= 60, got 0",
        ),
        (
            road(STRAIGHT, {"type": "roundabout"}),
            "road segment 1: config key 'type' must be one of ['straight', 'bend', 'signal', 'stop_sign', "
            "'speed_sign'], got 'roundabout'",
        ),
        (
            road(STRAIGHT, {"type": "signal"}, {"type": "stop_sign"}),
            "road segment 2 (stop_sign): config key 'type': a stop sign and a signal at one junction (with "
            "segment 1); a junction has one control",
        ),
        (
            road(STRAIGHT, {"type": "signal"}, {"type": "signal"}),
            "road segment 2 (signal): config key 'type': it overlaps the junction of segment 1 (two "
            "intersections need a straight or bend between them)",
        ),
        (
            road({"type": "straight", "length_ft": 3480}, {"type": "signal"}),
            "road segment 1 (signal): config key 'segment_length_ft': the segments reach 3520 ft, beyond the "
            "road's end at 3500 ft",
        ),
        (
            road(STRAIGHT, {"type": "bend", "radius_ft": 100, "angle_deg": 30, "grade": 2}),
            "road segment 1 (bend): unknown config key 'grade' for road segment 1",
        ),
        (
            {"road": {"preset": "downtown"}},
            "config key 'road.preset' must be one of 'intersections', 'closely_spaced', 'bends', 'mixed', "
            "got 'downtown'",
        ),
        (
            {"road": {"generate": {"bend_radius_ft": [10, 100]}}},
            "config key 'road.generate.bend_radius_ft' gives impossible segments: config key 'radius_ft' must be "
            ">= 30 and <= 100000, got 10",
        ),
        (
            {"road": {"generate": {"blocks": [20, 30]}}},
            "config key 'road.generate.blocks': 20 blocks need at least 7000 ft of road, more than "
            "'segment_length_ft' (3500)",
        ),
        (
            {**road(STRAIGHT), "percepts": ["speed", "gap_ahead", "light_state"]},
            "config key 'percepts': 'light_state' needs a signal on the road, and this road has none",
        ),
    ],
)
def test_impossible_roads_are_one_line_errors(config, message):
    assert error_of(config).startswith(message)


def test_segments_beat_the_default_preset():
    env = gym.make("pharos-street-v0", config=road(STRAIGHT))
    _, info = env.reset(seed=0)
    assert info["street"] == [{"type": "straight", "length_ft": 100, "speed_limit_ftps": None}]


def test_every_segment_key_is_documented():
    from envs.street.config import SEGMENT_TYPES
    from tools.config_table import DOC

    text = DOC.read_text()
    for kind, model in SEGMENT_TYPES.items():
        for key in model.model_fields:
            assert key == "type" or f"| `{kind}` | `{key}` |" in text, (kind, key)
