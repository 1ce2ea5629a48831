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


def action_index(action: object, n: int) -> int:
    """``action`` as an int if ``Discrete(n)`` contains it (an int, a NumPy integer or a 0-d integer
    array, as SB3 passes them), else ValueError: a float such as ``np.float32(1.0)``, a bool or a
    1-element array is not an action."""
    integer = isinstance(action, int | np.integer) and not isinstance(action, bool | np.bool_)
    if isinstance(action, np.ndarray) and action.shape == () and np.issubdtype(action.dtype, np.integer):
        integer, action = True, action.item()
    if not integer or not 0 <= int(action) < n:
        raise ValueError(f"action must be an integer in [0, {n - 1}], got {short_repr(action)}")
    return int(action)


def decode_command(action: object, lateral: bool = True) -> tuple[float, str]:
    """(acceleration ft/s^2, lane change) of an action index; ValueError if it is not in the action space."""
    index = action_index(action, len(ACCELERATIONS_FTPS2) * (len(LANE_CHANGES) if lateral else 1))
    lane, acc = divmod(index, len(ACCELERATIONS_FTPS2))
    return ACCELERATIONS_FTPS2[acc], LANE_CHANGES[lane]
