"""A highway-env style config dict -> the env's typed settings model, or one ``ValueError`` line.

highway-env's ``configure()`` is ``dict.update``: a typo such as ``"speed_limt_ftps"`` is stored and
silently ignored. Here the merged dict is validated by the task's pydantic model
(``envs.env_config``), and pydantic's report becomes one :class:`~icarus_common.errors.ConfigError`
(a ``ValueError``) in the wording of every config error (``icarus_common.errors``):
``zombies.count must be an integer in [0, 1000], got -1``.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import TypeVar

from pydantic import BaseModel

from icarus_common.errors import ConfigError, short_repr, validate_model

Settings = TypeVar("Settings", bound=BaseModel)


def merged(config: Mapping, delta: Mapping | None) -> dict:
    """A deep copy of ``config`` with ``delta`` applied; nested dicts are merged key by key, so
    ``{"zombies": {"count": 0}}`` changes the count and keeps the other zombie settings."""
    result = copy.deepcopy(dict(config))
    for key, value in (delta or {}).items():
        if isinstance(value, Mapping) and isinstance(result.get(key), Mapping):
            result[key] = merged(result[key], value)
        else:
            result[key] = copy.deepcopy(value)
    return result


def validated(model: type[Settings], config: object) -> Settings:
    """``model.model_validate(config)``, or a ConfigError naming the first bad key."""
    if not isinstance(config, Mapping):
        raise ConfigError(f"must be a dict, got {short_repr(config)}", key="config")
    return validate_model(model, config)
