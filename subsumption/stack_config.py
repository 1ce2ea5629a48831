"""``StackConfig``: the validated ``agent`` section of a subsumption experiment (``algorithm: subsumption``).

Example (YAML; ``configs/multilane_subsumption.yaml`` is this default stack written out)::

    agent:
      algorithm: subsumption
      defaults: {longitudinal: 0.0, lateral: keep}   # commands of a channel no module claims
      discretizer:                                   # bins shared by every learning module
        speed: [0, 10, 20, 30, 40, 50, 58.75, 63.75, 66, 71.25, 80, 100, 121]
        gap_ahead: [0, 25, 50, 100, 200, 350, 499.9, 501]
        ...
      layers:                                        # highest priority first
        - name: lane_change
          type: icarus
          channel: lateral
          percepts: [gap_ahead, lane_index, gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]
          applicability: {percept: gap_ahead, below: 200}
          reward: {progress: 0.01, speed_limit: 0, collision: -10, longitudinal_filter: 0,
                   lateral_filter: 1, constant: -0.33}
          learner: {alpha: 0.5, gamma: 0.95, epsilon: 0.1}
        - name: acceleration
          type: icarus
          channel: longitudinal
          percepts: [speed, gap_ahead]
          applicability: always
          reward: {progress: 0.01, speed_limit: -2, collision: -10, longitudinal_filter: 1, lateral_filter: 0}
          learner: {alpha: 0.5, gamma: 0.95, epsilon: 0.1}

Each layer is validated against its ``type``'s own model (:mod:`subsumption.layers`), so an error
names the key path inside the layer (``agent.layers.1.learner.alpha``); an unknown ``type`` names
``agent.layers.N.type`` and lists the registered types. Percept names are checked against the
Pharos/R percepts here and against the env's observation when the stack is built.
"""

from __future__ import annotations

import copy
from typing import Annotated, Any, Literal

from pydantic import BeforeValidator, Field, SerializeAsAny, ValidationError, model_validator
from pydantic_core import PydanticCustomError

from envs.commands import ACCELERATIONS_FTPS2
from envs.env_config import PharosConfig
from icarus.config import BinSpecField, IcarusConfig
from icarus.default_bins import highway_default_bins
from icarus_common.errors import ConfigError, Real, StrictModel, config_error, short_repr
from subsumption.arbiter import ARBITRATIONS
from subsumption.layers import MODULE_TYPES, LayerConfig
from subsumption.percept_view import KNOWN_PERCEPTS

#: Bins shared by the default stack's modules and by the monolithic Icarus of
#: configs/icarus_multilane.yaml: Icarus' default bins on the three-lane highway with lane changes
#: (``icarus.default_bins.highway_default_bins``, 500 ft sensor range) for the modules' percepts. The
#: gap_ahead edge at 200 ft is the lane-change module's applicability threshold, so applicable and
#: inapplicable situations never share a state.
DEFAULT_DISCRETIZER: dict[str, list[float]] = highway_default_bins(
    ("speed", "gap_ahead", "lane_index", "gap_ahead_left", "gap_behind_left", "gap_ahead_right", "gap_behind_right"),
    sensor_range_ft=500.0,
    lanes_count=3,
    lane_changes=True,
)

#: The learners' keywords in the default stack: configs/accel.yaml's (alpha 0.5 for big steps on
#: a nearly deterministic task); every other one is Icarus' default (icarus/config.py).
DEFAULT_LEARNER: dict[str, Any] = {"alpha": 0.5}

#: Vehicle "close ahead" for the lane-change module: 200 ft, 8 s of closing on a 40 ft/s zombie at
#: 65 ft/s, and a bin edge of DEFAULT_DISCRETIZER["gap_ahead"] (chosen here).
CLOSE_AHEAD_FT = 200.0

#: The env's default config: the default stack's reward weights are its reward weights.
_ENV = PharosConfig()

#: The progress reward of one decision at the speed limit: 0.01 x 66 ft/s x 0.5 s = 0.33. The product
#: is exactly the float 0.33 (no rounding needed) that the committed comparisons used: a test checks it.
STEP_AT_LIMIT_PROGRESS_REWARD = _ENV.progress_reward * _ENV.speed_limit_ftps * (1.0 / _ENV.policy_frequency)

#: The default stack (the issue's): a lane-change module above an always-applicable acceleration
#: module. Rewards: the acceleration module gets the env's longitudinal terms; the lane-change
#: module gets progress and collisions plus its own filter penalties, shifted by -0.33 per step
#: (= -0.01 x 66 ft/s x 0.5 s, the progress reward of a step at the limit) so that it is <= 0
#: below the limit: leaving the situations where it applies (value 0) is then never worse than
#: staying stuck behind a slow vehicle (see docs/subsumption.md, "Rewards").
DEFAULT_LAYERS: list[dict[str, Any]] = [
    {
        "name": "lane_change",
        "type": "icarus",
        "channel": "lateral",
        "percepts": [
            "gap_ahead",
            "lane_index",
            "gap_ahead_left",
            "gap_behind_left",
            "gap_ahead_right",
            "gap_behind_right",
        ],
        "applicability": {"percept": "gap_ahead", "below": CLOSE_AHEAD_FT},
        "reward": {
            "progress": _ENV.progress_reward,
            "speed_limit": 0.0,
            "collision": _ENV.collision_reward,
            "longitudinal_filter": 0.0,
            "lateral_filter": 1.0,
            "constant": -STEP_AT_LIMIT_PROGRESS_REWARD,
        },
        "learner": DEFAULT_LEARNER,
    },
    {
        "name": "acceleration",
        "type": "icarus",
        "channel": "longitudinal",
        "percepts": ["speed", "gap_ahead"],
        "applicability": "always",
        "reward": {
            "progress": _ENV.progress_reward,
            "speed_limit": _ENV.speed_limit_reward,
            "collision": _ENV.collision_reward,
            "longitudinal_filter": 1.0,
            "lateral_filter": 0.0,
            "constant": 0.0,
        },
        "learner": DEFAULT_LEARNER,
    },
]


def _validate_layer(value: Any) -> Any:
    """A layer mapping -> its type's config model; errors located inside the layer."""
    if isinstance(value, LayerConfig):
        return value
    if not isinstance(value, dict):
        raise PydanticCustomError("layer_type", "a layer is a mapping with name, type, channel, percepts, ...")
    if "type" not in value:
        raise _error("missing", ("type",), "missing; registered module types: {types}", value)
    module_type = MODULE_TYPES.get(value["type"]) if isinstance(value["type"], str) else None
    if module_type is None:
        raise _error(
            "unknown_module_type", ("type",), "unknown module type; registered module types: {types}", value["type"]
        )
    model = module_type.config_model
    try:
        return model.model_validate(value)
    except ValidationError as error:
        first = error.errors()[0]
        if first["type"] != "extra_forbidden":
            raise
        detail = config_error(error, model).detail  # names this layer type's keys
        raise _error("unknown_key", first["loc"], detail, {}) from None


def _error(kind: str, loc: tuple, message: str, value: Any) -> ValidationError:
    text = message.replace("{types}", ", ".join(sorted(MODULE_TYPES)))
    return ValidationError.from_exception_data(
        "layer", [{"type": PydanticCustomError(kind, "{text}", {"text": text}), "loc": loc, "input": value}]
    )


#: one entry of ``layers``: validated by its type's model, dumped with that model's fields
Layer = Annotated[SerializeAsAny[LayerConfig], BeforeValidator(_validate_layer)]


class ChannelDefaults(StrictModel):
    """Commands of a channel that no applicable module claims."""

    longitudinal: Real = Field(0.0, description="ft/s^2, one of the 7 accelerations (default: hold speed)")
    lateral: Literal["keep", "left", "right"] = Field("keep", description="default: keep the lane")

    @model_validator(mode="after")
    def _in_command_set(self) -> ChannelDefaults:
        if self.longitudinal not in ACCELERATIONS_FTPS2:
            raise ConfigError(
                f"must be one of {list(ACCELERATIONS_FTPS2)}, got {short_repr(self.longitudinal)}", key="longitudinal"
            )
        return self


class StackConfig(StrictModel):
    """A subsumption stack: its layers (highest priority first), shared bins, channel defaults."""

    layers: list[Layer] = Field(
        default_factory=lambda: copy.deepcopy(DEFAULT_LAYERS), min_length=1, description="highest priority first"
    )
    discretizer: dict[str, BinSpecField] | None = Field(
        default_factory=lambda: copy.deepcopy(DEFAULT_DISCRETIZER),
        description="percept -> bins, shared by every learning module without its own learner.discretizer",
    )
    defaults: ChannelDefaults = Field(default_factory=ChannelDefaults)
    arbitration: Literal[ARBITRATIONS] = Field(
        "priority",
        description="priority: the highest applicable module wins its channel (the paper's section 5, after Mahadevan "
        "& Connell 1991); most_cautious: the lowest acceleration any applicable longitudinal module asks for "
        "(chosen here; docs/subsumption.md)",
    )
    learning: Literal["winner", "all_applicable"] = Field(
        "winner",
        description="winner: only the module whose command ran learns from a step (as Mahadevan & Connell's "
        "modules learn while in control); all_applicable: every applicable learning module of the channel learns "
        "from it, with the command that ran (Q-learning is off-policy; chosen here)",
    )

    @model_validator(mode="after")
    def _consistent(self) -> StackConfig:
        names = [layer.name for layer in self.layers]
        for i, name in enumerate(names):
            if name in names[:i]:
                raise _error(
                    "duplicate_name",
                    ("layers", i, "name"),
                    f"layer name {name!r} is used twice; layer names must be unique",
                    name,
                )
        if self.discretizer is not None:
            for percept in self.discretizer:
                if percept not in KNOWN_PERCEPTS:
                    raise _error(
                        "unknown_percept",
                        ("discretizer", percept),
                        f"unknown percept; choose from {', '.join(KNOWN_PERCEPTS)}",
                        percept,
                    )
            IcarusConfig(discretizer=self.discretizer)  # the same edge checks as an Icarus discretizer
        for i, layer in enumerate(self.layers):
            learner = getattr(layer, "learner", None)
            if not isinstance(learner, IcarusConfig):
                continue  # only Icarus learners read the stack's bins
            own = learner.discretizer
            bins = own if own is not None else (self.discretizer or {})
            unbinned = [p for p in layer.percepts if p not in bins]
            if unbinned:
                where = f"layers.{i}.learner.discretizer" if own is not None else "discretizer"
                raise _error(
                    "unbinned_percept", ("layers", i, "percepts"), f"percept {unbinned[0]!r} has no bins in {where}", {}
                )
        return self

    def bins_for(self, layer: LayerConfig) -> dict[str, Any] | None:
        """The stack's bins restricted to ``layer``'s percepts (None without a stack discretizer)."""
        if self.discretizer is None:
            return None
        dumped = self.model_dump(mode="json")["discretizer"]
        return {p: dumped[p] for p in layer.percepts if p in dumped}
