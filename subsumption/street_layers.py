"""Subsumption layers for streets (``pharos-street-v0``, issue 13; paper section 5's "intersections
with traffic and closely-spaced intersections"): modules that apply near a stop line and near a
bend, above the paper's acceleration module, each an Icarus learner on its own percepts and reward.

- ``stop_line`` (channel longitudinal): applies while a stop line (light or stop sign) is less than
  ``STOP_LINE_RANGE_FT`` ahead; percepts speed, gap_ahead (queues), distance_to_stop_line,
  stop_line_kind, light_state, light_time; reward: the env's longitudinal terms with its violation
  term (-5 a violation) and the v1 time term as a constant (-0.02/s x 0.5 s), so waiting costs.
- ``bend`` (channel longitudinal): applies from ``BEND_RANGE_FT`` before a bend to its end; percepts
  speed, gap_ahead, distance_to_bend, bend_advisory_speed; reward: the longitudinal terms with the
  bend_speed term (-2 per s too fast) and the time constant.
- ``acceleration`` (always): the paper's module (speed, gap_ahead; speed_limit where the road has
  speed signs), the env's longitudinal terms and the time constant.

A higher layer subsumes the channel while it applies; both street modules share the acceleration
module's channel, so near a light the light module drives and elsewhere the acceleration module.
``street_layers(features)`` gives the layers a road's features call for (a layer needing a percept
the road lacks is left out); configs/street_subsumption.yaml writes the full stack out.
"""

from __future__ import annotations

import copy
from typing import Any

from envs.street.config import StreetConfig
from icarus.default_bins import street_default_bins

_ENV = StreetConfig()

STOP_LINE_RANGE_FT = 150.0
"""The stop-line module applies within 150 ft of a stop line: the stopping distance from the 44 ft/s
limit at 10 ft/s^2 (97 ft) plus a second's travel (44 ft), rounded up; also a bin edge of Icarus'
distance_to_stop_line (``icarus.default_bins.street_default_bins``), so applicable and other states never
share a bin."""

BEND_RANGE_FT = 100.0
"""The bend module applies from 100 ft before a bend: slowing from 44 to 23 ft/s (the preset's
tightest advisory) at 10 ft/s^2 takes 70 ft; a bin edge of distance_to_bend."""

TIME_PER_DECISION = _ENV.time_reward / _ENV.policy_frequency
"""The env's time term over one decision (-0.02/s x 0.5 s = -0.01), as a module constant."""

LEARNER: dict[str, Any] = {"alpha": 0.5}
"""configs/accel.yaml's learning rate, as the highway stacks (subsumption.stack_config.DEFAULT_LEARNER)."""


def _reward(**terms: float) -> dict[str, float]:
    base = {
        "progress": _ENV.progress_reward,
        "speed_limit": _ENV.speed_limit_reward,
        "collision": _ENV.collision_reward,
        "longitudinal_filter": 1.0,
        "lateral_filter": 0.0,
        "constant": TIME_PER_DECISION,
        "violation": 0.0,
        "bend_speed": 0.0,
    }
    return {**base, **terms}


STREET_LAYERS: list[dict[str, Any]] = [
    {
        "name": "stop_line",
        "type": "icarus",
        "channel": "longitudinal",
        "percepts": ["speed", "gap_ahead", "distance_to_stop_line", "stop_line_kind", "light_state", "light_time"],
        "applicability": {"percept": "distance_to_stop_line", "below": STOP_LINE_RANGE_FT},
        "reward": _reward(violation=_ENV.violation_reward),
        "learner": LEARNER,
    },
    {
        "name": "bend",
        "type": "icarus",
        "channel": "longitudinal",
        "percepts": ["speed", "gap_ahead", "distance_to_bend", "bend_advisory_speed"],
        "applicability": {"percept": "distance_to_bend", "below": BEND_RANGE_FT},
        "reward": _reward(bend_speed=_ENV.bend_speed_reward),
        "learner": LEARNER,
    },
    {
        "name": "acceleration",
        "type": "icarus",
        "channel": "longitudinal",
        "percepts": ["speed", "gap_ahead", "speed_limit"],
        "applicability": "always",
        "reward": _reward(),
        "learner": LEARNER,
    },
]


def street_layers(percept_names) -> list[dict[str, Any]]:
    """STREET_LAYERS for an env with these percepts: a street module whose applicability percept the
    env lacks is left out, and percepts the env lacks are dropped from the acceleration module."""
    names = set(percept_names)
    layers = []
    for layer in copy.deepcopy(STREET_LAYERS):
        if layer["applicability"] != "always" and layer["applicability"]["percept"] not in names:
            continue
        layer["percepts"] = [p for p in layer["percepts"] if p in names]
        layers.append(layer)
    return layers


def street_stack(percept_names, sensor_range_ft: float = 500.0) -> dict[str, Any]:
    """The ``agent`` section of the street stack for an env with these percepts."""
    return {
        "algorithm": "subsumption",
        "defaults": {"longitudinal": 0.0},
        "discretizer": street_default_bins(percept_names, sensor_range_ft),
        "layers": street_layers(percept_names),
    }
