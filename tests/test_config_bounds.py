"""Every number key of every config model refuses what no physical quantity is: NaN, infinities,
1e308 and integers beyond float range, with one line naming the key.

The keys are found by walking the pydantic models (nested sections, list items, the street's
segment types and generate ranges), so a key added later is covered without editing this file.
"""

from __future__ import annotations

import typing

import pytest
from pydantic import BaseModel

from baselines.dqn_config import DqnConfig
from baselines.ppo_config import PpoConfig
from baselines.rule_based_config import RuleBasedConfig
from envs.config_validation import merged, validated
from envs.street.config import SEGMENT_TYPES
from icarus.active_agent import ActiveIcarusConfig
from icarus.config import IcarusConfig
from icarus_common.errors import ConfigError, bare_annotation, is_number, item_annotation, short_repr, validate_model
from subsumption.module_rewards import ModuleRewardConfig
from subsumption.stack_config import ChannelDefaults
from tools.config_table import TASKS

VALUES = [float("nan"), float("inf"), float("-inf"), 1e308, -1e308, 10**400, -(10**400)]
VALUE_IDS = ["nan", "inf", "-inf", "1e308", "-1e308", "10**400", "-10**400"]


def _numeric(annotation) -> bool:
    bare = bare_annotation(annotation)
    return is_number(bare) or bare is int


def number_keys(model: type[BaseModel], prefix: str = "") -> list[tuple[str, str]]:
    """(dotted key, "value" | "item") of every number field of ``model`` and its sections."""
    found = []
    for name, field in model.model_fields.items():
        bare = bare_annotation(field.annotation)
        if isinstance(bare, type) and issubclass(bare, BaseModel):
            found += number_keys(bare, f"{prefix}{name}.")
        elif typing.get_origin(bare) is list and _numeric(item_annotation(bare)):
            found.append((prefix + name, "item"))
        elif typing.get_origin(bare) is dict and _numeric(item_annotation(bare)):
            found.append((prefix + name, "entry"))
        elif _numeric(field.annotation):
            found.append((prefix + name, "value"))
    return found


def _nested(key: str, value):
    for part in reversed(key.split(".")):
        value = {part: value}
    return value


def _default_at(model: type[BaseModel], key: str):
    """The default of ``key`` (inside a section that is off by default: its model's defaults)."""
    *sections, name = key.split(".")
    node: BaseModel = model()
    for part in sections:
        inner = getattr(node, part)
        node = inner if inner is not None else bare_annotation(type(node).model_fields[part].annotation)()
    return getattr(node, name)


def _given(model, key, kind, value):
    """The value to write at ``key`` and the key path the error must name."""
    if kind == "item":
        default = list(_default_at(model, key) or [1, 2])
        return [value, *default[1:]], f"{key}.0"
    if kind == "entry":
        return {"signal": value}, f"{key}.signal"
    return value, key


ENV_CASES = [(env_id, key, kind) for env_id, model in TASKS.items() for key, kind in number_keys(model)]


@pytest.mark.parametrize("value", VALUES, ids=VALUE_IDS)
@pytest.mark.parametrize(("env_id", "key", "kind"), ENV_CASES, ids=[f"{e}:{k}" for e, k, _ in ENV_CASES])
def test_every_env_number_key_refuses_non_physical_values(env_id, key, kind, value):
    model = TASKS[env_id]
    given, named = _given(model, key, kind, value)
    with pytest.raises(ConfigError) as caught:
        validated(model, merged(model().model_dump(), _nested(key, given)))
    message = str(caught.value)
    if key.startswith("road.generate.") and kind == "item":  # a [low, high] range: checked as a pair
        assert message.startswith((f"{named} ", f"{key} ")) and short_repr(value) in message, message
    else:
        assert message.startswith(f"{named} must be ") and message.endswith(f", got {short_repr(value)}"), message
    assert "\n" not in message and len(message) < 300


SEGMENT_EXAMPLES = {
    "straight": {"type": "straight", "length_ft": 100.0},
    "bend": {"type": "bend", "radius_ft": 100.0, "angle_deg": 10.0},
    "signal": {"type": "signal"},
    "stop_sign": {"type": "stop_sign"},
    "speed_sign": {"type": "speed_sign", "speed_limit_ftps": 30.0},
}
SEGMENT_CASES = [(kind, key) for kind, model in SEGMENT_TYPES.items() for key, _ in number_keys(model)]


@pytest.mark.parametrize("value", VALUES, ids=VALUE_IDS)
@pytest.mark.parametrize(("kind", "key"), SEGMENT_CASES, ids=[f"{k}:{key}" for k, key in SEGMENT_CASES])
def test_every_segment_number_key_refuses_non_physical_values(kind, key, value):
    model = TASKS["pharos-street-v0"]
    road = {"traffic": None, "road": {"segments": [{**SEGMENT_EXAMPLES[kind], key: value}]}}
    with pytest.raises(ConfigError) as caught:
        validated(model, merged(model().model_dump(), road))
    message = str(caught.value)
    assert message.startswith(f"road.segments.0.{key} must be ") and message.endswith(f", got {short_repr(value)}")


AGENT_MODELS = {
    "icarus": IcarusConfig,
    "active_icarus": ActiveIcarusConfig,
    "dqn": DqnConfig,
    "ppo": PpoConfig,
    "rule_based": RuleBasedConfig,
    "subsumption layer reward": ModuleRewardConfig,
    "subsumption defaults": ChannelDefaults,
}
AGENT_CASES = [(name, key, kind) for name, model in AGENT_MODELS.items() for key, kind in number_keys(model)]
AGENT_CASES += [
    (name, f"discretizer.speed.{end}", "value") for name in ("icarus", "active_icarus") for end in ("low", "high")
]


@pytest.mark.parametrize("value", VALUES, ids=VALUE_IDS)
@pytest.mark.parametrize(("algorithm", "key", "kind"), AGENT_CASES, ids=[f"{a}:{k}" for a, k, _ in AGENT_CASES])
def test_every_agent_number_key_refuses_non_physical_values(algorithm, key, kind, value):
    model = AGENT_MODELS[algorithm]
    if key.startswith("discretizer.speed."):
        bins = {"low": 0.0, "high": 10.0, "bins": 2, key.rsplit(".", 1)[1]: value}
        data, named = {"discretizer": {"speed": bins}}, f"agent.{key}"
    else:
        given, named = _given(model, key, kind, value)
        data, named = _nested(key, given), f"agent.{named}"
    with pytest.raises(ConfigError) as caught:
        validate_model(model, data, source="exp.yaml", prefix="agent")
    message = str(caught.value)
    assert message.startswith(f"exp.yaml: {named} must be "), message
    assert message.endswith(f", got {short_repr(value)}") and "\n" not in message, message


def test_the_walk_finds_the_keys_of_the_reports():
    """The keys the reliability reports named, so the walk cannot silently find nothing."""
    street = {key for key, _ in number_keys(TASKS["pharos-street-v0"])}
    assert {"zombies.speed_jitter_ftps", "progress_reward", "road.generate.probabilities", "road.generate.blocks"} <= (
        street
    )
    assert {"length_ft"} == {key for key, _ in number_keys(SEGMENT_TYPES["straight"])} - {"speed_limit_ftps"}
    assert {"width_ft", "green_s", "yellow_s"} <= {key for key, _ in number_keys(SEGMENT_TYPES["signal"])}
    assert {"learning_rate", "buffer_size", "policy_kwargs.net_arch"} <= {key for key, _ in number_keys(DqnConfig)}
    assert {"alpha", "planning_limit", "delta"} <= {key for key, _ in number_keys(IcarusConfig)}
