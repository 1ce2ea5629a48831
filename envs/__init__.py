"""Pharos/R environments, registered with gymnasium on import (gymnasium 1.4 reads no plugins).

Registration is idempotent (re-import and ``importlib.reload`` are silent) and by entry-point string,
so ``import envs`` imports neither highway-env nor ``pharos_remote``; the env classes load on
``gym.make``. ``gym.make("envs:pharos-accel-v0")`` works too.

The v0 tasks stay registered unchanged beside v1 (committed results were made on them); gymnasium's
"is out of date, consider upgrading to v1" warning on ``gym.make`` of a v0 id is silenced for these
ids only, as v1 is a different task (random traffic, a time term), not a fix of v0.
"""

import warnings

from gymnasium.envs.registration import register, registry

from envs.commands import ACCELERATIONS_FTPS2, LANE_CHANGES

ENV_IDS = {
    "pharos-accel-v0": "envs.acceleration_task:PharosAccelEnv",
    "pharos-multilane-v0": "envs.multilane_task:PharosMultilaneEnv",
    "pharos-accel-v1": "envs.acceleration_task:PharosAccelV1Env",
    "pharos-multilane-v1": "envs.multilane_task:PharosMultilaneV1Env",
    "pharos-street-v0": "envs.street.task:PharosStreetEnv",
    "pharos-remote-v0": "pharos_remote.client:RemoteEnv",
    "pharos-multilane-active-v0": "envs.active_perception:PharosMultilaneActiveEnv",
    "pharos-street-active-v0": "envs.street.active:PharosStreetActiveEnv",
    "pharos-street-v1": "envs.street.task_v1:PharosStreetV1Env",
}

for _env_id, _entry_point in ENV_IDS.items():
    if _env_id not in registry:
        register(id=_env_id, entry_point=_entry_point)

warnings.filterwarnings(
    "ignore", message=r".*The environment pharos-[a-z]+-v0 is out of date", category=DeprecationWarning
)

__all__ = ["ACCELERATIONS_FTPS2", "ENV_IDS", "LANE_CHANGES"]
