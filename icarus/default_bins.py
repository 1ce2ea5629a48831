"""Icarus' default bins on the Pharos/R envs: what Icarus uses when its config gives no discretizer.

The bins are the agent's choice, so they live here, not in ``envs``: an env exposes task facts (on
``env.unwrapped``, also exported by ``RemoteEnv``) and :func:`pharos_default_bins` picks the bins from them:

* ``percept_names``: which rows to take (a percept with no row is left out, e.g. ``lane_change_active``);
* ``road_kind``: ``"highway"`` (the accel and multi-lane ids) or ``"street"`` (the street ids), the table;
* ``lane_changes``: the highway speed row (49 bins of 2.5 ft/s on one lane, 12 coarser bins with lane changes);
* ``sensor_range_ft``: the distance rows are cut below it, with a last bin for "nothing in range";
* ``lanes_count``: one ``lane_index`` bin per lane;
* ``fine_gap_bins``: the fine near-gap rows (on in ``pharos-street-v1``, off on the other released ids);
* ``sensed_percepts`` and ``none_reading`` (the active ids only): a first bin for "none" on every sensed
  percept; ``closing_speed`` is left out, as the passive defaults of those ids' shipped configs leave it out.

The numbers are the shipped configs' bins (configs/accel.yaml, configs/icarus_multilane.yaml,
configs/icarus_street.yaml), so a bare ``agent: {algorithm: icarus}`` learns as the documented configs do;
tests/icarus/test_default_bins.py pins them for every registered id.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

# Highway -----------------------------------------------------------------------------------------

ACCEL_SPEED_BINS = {"low": -1.25, "high": 121.25, "bins": 49}
"""configs/accel.yaml: speeds from rest are multiples of 2.5 ft/s (5 ft/s^2 for 0.5 s); one bin per
reachable speed, centred on it, so 65 ft/s (the best below the 66 ft/s limit) and 67.5 ft/s differ."""

MULTILANE_SPEED_BINS = [0, 10, 20, 30, 40, 50, 58.75, 63.75, 66, 71.25, 80, 100, 121]
"""configs/icarus_multilane.yaml and configs/multilane_subsumption.yaml: coarse below the zombies'
40/50 ft/s, fine around the 66 ft/s limit; 12 bins keep the multi-lane table small."""

CLOSING_SPEED_BINS = [-100, -10, -2.5, 2.5, 10, 100]
"""configs/accel_slow_leader.yaml: opening fast/slowly, about equal (within one 2.5 ft/s step), closing."""

CLOSING_SPEED_FINE_BINS = [-100, -10, -2.5, 2.5, 5, 10, 20, 100]
"""``fine_gap_bins``: closing split at 5, 10 and 20 ft/s, where a rear-end at a short gap is decided."""

GAP_AHEAD_EDGES_FT = (0, 25, 50, 100, 200, 350)
"""configs/accel.yaml's gap edges below the sensor range; a last bin holds "nothing in range"."""

SIDE_GAP_AHEAD_EDGES_FT = (0, 0.5, 50, 200)
SIDE_GAP_BEHIND_EDGES_FT = (0, 0.5, 30)
"""configs/icarus_multilane.yaml: 0 (no lane, or a car alongside) is its own bin."""

FINE_GAP_AHEAD_EDGES_FT = (0, 5, 10, 15, 20, 25, 35, 50, 100, 200, 350)
FINE_SIDE_GAP_AHEAD_EDGES_FT = (0, 0.5, 10, 25, 50, 200)
FINE_SIDE_GAP_BEHIND_EDGES_FT = (0, 0.5, 10, 30)
"""``fine_gap_bins``: 5-10 ft bins below 50 ft of gap (the default's first bin lumps 0-25 ft ahead, its side
bins 1 ft with 49 ft); 0 alone as before."""

# Street ------------------------------------------------------------------------------------------

STREET_SPEED_BINS = [-0.1, 1.25, 6.25, 13.75, 21.25, 28.75, 33.75, 38.75, 41.25, 43.75, 48.75, 60, 121]
"""Speeds from rest are multiples of 2.5 ft/s: 0 (stopped: below stop_speed_ftps) in its own bin, then coarse
below 30 ft/s, one bin each for 40 and 42.5 (the best below the 44 ft/s limit), 45-47.5 just above it."""


def _below_range(edges, sensor_range_ft: float) -> list[float]:
    return [float(e) for e in edges if e < sensor_range_ft - 0.1]


def highway_default_bins(
    percepts: Iterable[str],
    *,
    sensor_range_ft: float = 500.0,
    lanes_count: int = 1,
    lane_changes: bool = False,
    fine: bool = False,
) -> dict[str, list[float] | dict[str, float]]:
    """Icarus' default bins on the highway ids (``pharos-accel-*``, ``pharos-multilane-*``), per percept:

    * ``speed``: ``ACCEL_SPEED_BINS`` on the one-lane task, ``MULTILANE_SPEED_BINS`` with ``lane_changes``;
    * ``gap_ahead``: ``[0, 25, 50, 100, 200, 350, R - 0.1, R + 1]`` for sensor range ``R``
      (the edges below ``R``; the last bin is "nothing in range", which reads ``R``);
    * ``closing_speed``: ``CLOSING_SPEED_BINS``; ``closing_speed_left``/``_right``: ``CLOSING_SPEED_FINE_BINS``;
    * ``lane_index``: one bin per lane (edges at -0.5, 0.5, ...);
    * ``gap_ahead_left``/``_right``: ``[0, 0.5, 50, 200, R + 1]``; ``gap_behind_left``/``_right``:
      ``[0, 0.5, 30, R + 1]``;
    * ``lane_change_active``: not discretised (a lane change lasts about three decisions and the lane
      gaps already show it).

    :param fine: ``fine_gap_bins``: the gaps' ``FINE_*_EDGES_FT`` and ``CLOSING_SPEED_FINE_BINS``
    """
    r = float(sensor_range_ft)
    ahead_edges = FINE_GAP_AHEAD_EDGES_FT if fine else GAP_AHEAD_EDGES_FT
    side_ahead = [*_below_range(FINE_SIDE_GAP_AHEAD_EDGES_FT if fine else SIDE_GAP_AHEAD_EDGES_FT, r), r + 1]
    side_behind = [*_below_range(FINE_SIDE_GAP_BEHIND_EDGES_FT if fine else SIDE_GAP_BEHIND_EDGES_FT, r), r + 1]
    table: dict[str, list[float] | dict[str, float]] = {
        "speed": list(MULTILANE_SPEED_BINS) if lane_changes else dict(ACCEL_SPEED_BINS),
        "gap_ahead": [*_below_range(ahead_edges, r), r - 0.1, r + 1],
        "closing_speed": list(CLOSING_SPEED_FINE_BINS if fine else CLOSING_SPEED_BINS),
        "closing_speed_left": list(CLOSING_SPEED_FINE_BINS),
        "closing_speed_right": list(CLOSING_SPEED_FINE_BINS),
        "lane_index": [i - 0.5 for i in range(int(lanes_count) + 1)],
        "gap_ahead_left": side_ahead,
        "gap_ahead_right": list(side_ahead),
        "gap_behind_left": side_behind,
        "gap_behind_right": list(side_behind),
    }
    return {name: table[name] for name in percepts if name in table}


def street_default_bins(
    percepts: Iterable[str], sensor_range_ft: float = 500.0, *, fine: bool = False
) -> dict[str, list[float]]:
    """Icarus' default bins on the street ids (the stop-line edges at 30 ft, the stop zone, and 150 ft,
    where the stop-line module of subsumption/street_layers.py applies).

    :param fine: ``fine_gap_bins`` (on in ``pharos-street-v1``): ``gap_ahead`` and ``closing_speed`` take
        their ``*_fine`` rows, 5-10 ft bins below 50 ft of gap and 2.5-10 ft/s bins of closing, where a
        rear-end is decided. The v1 percepts' rows are used only by v1 (``stopping_margin_ft``: 5 ft bins
        either side of 0, where stop or go is decided; ``light_time_left_s``: 0 "not yellow" alone, then 1 s bins).
    """
    r = float(sensor_range_ft)

    def distance(*edges: float) -> list[float]:  # edges below the range, then "nothing in range" alone
        return [*(e for e in edges if e < r - 0.1), r - 0.1, r + 1]

    table = {
        "speed": STREET_SPEED_BINS,
        "gap_ahead": distance(0, 25, 50, 100, 200),
        "gap_ahead_fine": distance(0, 5, 10, 15, 20, 25, 35, 50, 100, 200),
        "closing_speed": CLOSING_SPEED_BINS,
        "closing_speed_fine": CLOSING_SPEED_FINE_BINS,
        "distance_to_stop_line": distance(0, 10, 20, 30, 50, 80, 120, 150),
        "stop_line_kind": [-0.5, 0.5, 1.5, 2.5],
        "light_state": [-0.5, 0.5, 1.5, 2.5, 3.5],
        "light_time": [0, 1.5, 3, 601],
        "distance_to_bend": distance(0, 0.5, 25, 50, 100, 200),
        "bend_advisory_speed": [0, 25, 30, 35, 40, 45, 121],
        "speed_limit": [0, 32.5, 37.5, 42.5, 132],
        "stopping_margin_ft": [-400, -20, -10, -5, 0, 5, 10, 20, 40, 80, 150, *distance()],
        "light_time_left_s": [-0.5, 0.01, 1, 2, 3, 61],
        "distance_to_speed_sign": distance(0, 50, 100, 200, 350),
        "next_speed_limit": [0, 32.5, 37.5, 42.5, 132],
        "cross_gap_enough": [-0.5, 0.5, 1.5, 2.5],
        "stopped_at_sign": [-0.5, 0.5, 1.5, 2.5, 3.5, 4.5],
    }
    rows = {name: f"{name}_fine" if fine and f"{name}_fine" in table else name for name in percepts}
    return {name: [float(e) for e in table[row]] for name, row in rows.items() if row in table}


# The rule ----------------------------------------------------------------------------------------

ROAD_KINDS = ("highway", "street")
"""The values of the ``road_kind`` task fact that Icarus has default bins for."""

TASK_FACTS = (
    "road_kind",
    "percept_names",
    "sensor_range_ft",
    "lanes_count",
    "lane_changes",
    "fine_gap_bins",
    "sensed_percepts",
    "none_reading",
)
"""The env attributes :func:`pharos_default_bins` reads (module docstring); ``pharos_remote`` exports them."""


def pharos_default_bins(facts: Mapping[str, Any]) -> dict[str, list[float] | dict[str, float]] | None:
    """Icarus' default bins for an env with these task facts (``TASK_FACTS`` -> value, None when the env
    has no such attribute), or None if its ``road_kind`` is none of ``ROAD_KINDS``.

    On the active ids (``sensed_percepts`` set) the passive table's rows get a first bin for
    ``none_reading`` on every sensed percept, and ``closing_speed`` is left out; on the active street the
    passive rows are ``pharos-street-v0``'s default (not fine, whatever ``fine_gap_bins`` says).
    """
    kind = facts.get("road_kind")
    if kind not in ROAD_KINDS:
        return None
    names = tuple(facts["percept_names"])
    sensed = frozenset(facts.get("sensed_percepts") or ())
    fine = bool(facts.get("fine_gap_bins"))
    sensor_range_ft = float(facts["sensor_range_ft"])
    if kind == "street":
        bins = street_default_bins(names, sensor_range_ft, fine=fine and not sensed)
    else:
        bins = highway_default_bins(
            names,
            sensor_range_ft=sensor_range_ft,
            lanes_count=int(facts["lanes_count"]),
            lane_changes=bool(facts["lane_changes"]),
            fine=fine,
        )
    if not sensed:
        return bins
    none = float(facts["none_reading"])
    return {
        name: [none, *spec] if name in sensed and isinstance(spec, list) else spec
        for name, spec in bins.items()
        if name != "closing_speed"
    }
