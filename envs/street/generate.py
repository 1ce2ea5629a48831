"""A street sampled from a ``road.generate`` spec (or a preset's) with the env's ``np_random``.

Blocks (bend, signal, stop_sign, speed_sign) are drawn with the spec's weights, each after a
straight of ``straight_length_ft``, until the next block would not fit before ``segment_length_ft``;
at most ``max_tries`` draws of the whole street are made for one with at least the spec's fewest
blocks, then a one-line ValueError names the key to change. Every number is drawn in a fixed order
from the generator handed in, so the same reset seed gives the same street.
"""

from __future__ import annotations

import numpy as np

from envs.street.config import LAST_STRAIGHT_FT, GenerateConfig, StraightSegment, parse_segment


def _uniform(rng: np.random.Generator, bounds) -> float:
    low, high = bounds
    return float(low) if low == high else float(rng.uniform(low, high))


def _block(kind: str, spec: GenerateConfig, rng: np.random.Generator) -> dict:
    if kind == "bend":
        return {
            "type": "bend",
            "radius_ft": _uniform(rng, spec.bend_radius_ft),
            "angle_deg": _uniform(rng, spec.bend_angle_deg),
            "direction": "left" if rng.random() < 0.5 else "right",
        }
    if kind == "signal":
        green, yellow, red = (_uniform(rng, spec.green_s), _uniform(rng, spec.yellow_s), _uniform(rng, spec.red_s))
        return {
            "type": "signal",
            "green_s": green,
            "yellow_s": yellow,
            "red_s": red,
            "offset_s": _uniform(rng, [0.0, green + yellow + red]),
            "cross_traffic": spec.cross_traffic,
        }
    if kind == "stop_sign":
        return {"type": "stop_sign"}
    return {"type": "speed_sign", "speed_limit_ftps": _uniform(rng, spec.speed_limit_ftps)}


def _kind(spec: GenerateConfig, kinds: list[str], weights, placed: int, rng: np.random.Generator) -> str:
    """The next block's kind: drawn with the weights, or the spec's fixed ``sequence`` (no draw)."""
    sequence = getattr(spec, "sequence", None)
    if sequence:
        return sequence[placed % len(sequence)]
    return kinds[int(rng.choice(len(kinds), p=weights))]


def generate_segments(spec: GenerateConfig, road_length_ft: float, rng: np.random.Generator) -> list:
    """The segment models of one sampled street (validated as a ``road.segments`` list would be)."""
    kinds = [k for k, p in spec.probabilities.items() if p > 0]
    weights = np.array([spec.probabilities[k] for k in kinds], dtype=float)
    weights = weights / weights.sum() if len(kinds) else weights
    for _ in range(spec.max_tries):
        wanted = int(rng.integers(spec.blocks[0], spec.blocks[1] + 1))
        models: list = []
        at = 0.0
        placed = 0
        while placed < wanted:
            straight = StraightSegment(length_ft=_uniform(rng, spec.straight_length_ft))
            block = _block(_kind(spec, kinds, weights, placed, rng), spec, rng)
            model = parse_segment(len(models) + 1, block)
            if at + straight.length_along_ft + model.length_along_ft + LAST_STRAIGHT_FT > road_length_ft:
                break
            models += [straight, model]
            at += straight.length_along_ft + model.length_along_ft
            placed += 1
        if placed >= spec.blocks[0]:
            return models
    raise ValueError(
        f"config key 'road.generate': no street with at least {spec.blocks[0]} blocks fits in "
        f"'segment_length_ft' ({road_length_ft:g} ft) in {spec.max_tries} tries; lower blocks or the lengths"
    )
