"""The Pharos/R lap rule: when a truncated episode is a finished lap.

An episode ends with ``truncated=True`` both at the end of the segment (a lap) and at the lap-time
limit (no lap); a collision ends it with ``terminated=True``. Measuring code (``lab.measure``) and
the agents' ``rollout/lap_time_mean`` ask this rule, through :meth:`envs.pharos_env.PharosEnv.lap_completed`
where only the env is at hand.
"""

from __future__ import annotations


def lap_completed(info: dict, segment_length_ft: float | None) -> bool:
    """Whether an episode whose last step returned ``info`` finished its lap: the robot is past the
    segment's end without a crash. ``segment_length_ft`` None (an env without a segment): any
    uncrashed end counts."""
    if info.get("crashed", False):
        return False
    position = info.get("position_ft")
    if segment_length_ft is None or position is None:
        return True
    return float(position) >= float(segment_length_ft)
