"""The robot's command set (paper section 3) and its index encoding; no simulator imports."""

from __future__ import annotations

import numpy as np

from icarus_common.errors import short_repr

ACCELERATIONS_FTPS2: tuple[float, ...] = (-20.0, -10.0, -5.0, 0.0, 5.0, 10.0, 20.0)
"""Paper section 3: decelerate at 20, 10 or 5 ft/s^2, no acceleration, accelerate at 5, 10 or 20 ft/s^2.
Action index i of ``pharos-accel-v0`` means ``ACCELERATIONS_FTPS2[i]``."""

LANE_CHANGES: tuple[str, ...] = ("keep", "left", "right")
"""Lateral part of a ``pharos-multilane-v0`` command. "left" is towards lane 0 (highway-env's LANE_LEFT)."""

LANE_STEP = {"keep": 0, "left": -1, "right": +1}
"""Change of highway-env lane id requested by each lateral command."""


def encode_command(acceleration_ftps2: float, lane_change: str = "keep", lateral: bool = True) -> int:
    """Action index of (acceleration, lane change): ``lane_index * 7 + acceleration_index`` in multi-lane.

    Raises ValueError for a value outside the command set: that is a caller bug, not an inappropriate
    command (those are filtered by the env, never raised).
    """
    try:
        a = ACCELERATIONS_FTPS2.index(float(acceleration_ftps2))
    except (ValueError, TypeError):
        raise ValueError(
            f"acceleration_ftps2 must be one of {list(ACCELERATIONS_FTPS2)}, got {acceleration_ftps2!r}"
        ) from None
    if lane_change not in LANE_CHANGES:
        raise ValueError(f"lane_change must be one of {list(LANE_CHANGES)}, got {lane_change!r}")
    if not lateral and lane_change != "keep":
        raise ValueError(f"this task has one lane: lane_change must be 'keep', got {lane_change!r}")
    return LANE_CHANGES.index(lane_change) * len(ACCELERATIONS_FTPS2) + a


def decode_command(action: object, lateral: bool = True) -> tuple[float, str]:
    """(acceleration ft/s^2, lane change) of an action index; ValueError if it is not in the action space."""
    n = len(ACCELERATIONS_FTPS2) * (len(LANE_CHANGES) if lateral else 1)
    if isinstance(action, np.ndarray) and action.size == 1:
        action = action.item()
    try:
        index = int(action)  # accepts numpy integers and 0-d arrays, as SB3 passes them
    except (TypeError, ValueError, OverflowError):  # OverflowError: int(inf)
        raise ValueError(f"action must be an integer in [0, {n - 1}], got {short_repr(action)}") from None
    if index != action or not 0 <= index < n:
        raise ValueError(f"action must be an integer in [0, {n - 1}], got {short_repr(action)}")
    lane, acc = divmod(index, len(ACCELERATIONS_FTPS2))
    return ACCELERATIONS_FTPS2[acc], LANE_CHANGES[lane]
