"""Applicability conditions: when a module may claim its command channel (Mahadevan & Connell 1991).

A condition is a predicate over the env's named percepts, written in config as one of

* ``always`` (the string): the module always applies;
* ``{percept: NAME, below: B}`` / ``{percept: NAME, above: A}`` / both: ``A < value < B``
  (strict on both sides, so a bin edge of the discretiser at B separates applicable states from
  the others exactly: the discretiser puts a value on an edge in the bin above it);
* ``{percept: NAME, at_least: A}``: ``value >= A`` (inclusive, for a margin such as v1's
  ``stopping_margin_ft >= 0``; combinable with ``below``);
* ``{percept: NAME, in: [V, ...]}``: the value is one of the listed codes (``light_state`` in
  ``[2, 3]``: yellow or red; codes are small integers, exact in float32);
* ``{stoppable: {distance: NAME, speed: NAME, braking_ftps2: B}}``: a stop before the point
  ``distance`` ft ahead is still possible at ``B`` ft/s^2, ``distance - speed^2 / (2 B) >= 0``: two
  percepts combined (on pharos-street-v0, which has no ``stopping_margin_ft`` percept);
* ``{all: [COND, ...]}`` / ``{any: [COND, ...]}``: conjunction / disjunction.

Example: the stop-line module of ``configs/street_stack_v0.yaml`` applies on yellow or red while
a stop is possible, ``{all: [{percept: light_state, in: [2, 3]}, {stoppable: {...}}]}``; the
lane-change module of ``configs/multilane_subsumption.yaml`` applies when a vehicle
is close ahead, ``{percept: gap_ahead, below: 200}``.

:class:`ConditionConfig` is the validated config form; :func:`compile_condition` turns it into a
:class:`Condition` bound to the env's percept order.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_serializer, model_validator

from subsumption.percept_view import check_percept_name


class StoppableConfig(BaseModel):
    """A stop before a point ahead is still possible: ``distance - speed^2 / (2 braking) >= 0``."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    distance: str = Field(..., description="percept: ft to the point to stop before (e.g. distance_to_stop_line)")
    speed: str = Field("speed", description="percept: the robot's speed, ft/s")
    braking_ftps2: float = Field(
        20.0,
        gt=0,
        allow_inf_nan=False,
        description="ft/s^2 of braking (default 20: the hardest command, paper section 3)",
    )

    @field_validator("distance", "speed")
    @classmethod
    def _known(cls, value: str) -> str:
        check_percept_name(value)
        return value


class ConditionConfig(BaseModel):
    """One applicability condition; exactly one of ``always``, ``percept``, ``stoppable``, ``all``, ``any``."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    always: bool | None = Field(None, description="true: always applicable (written as the string 'always')")
    percept: str | None = Field(None, description="the percept a threshold reads")
    below: float | None = Field(None, allow_inf_nan=False, description="applies while the percept is < below")
    above: float | None = Field(None, allow_inf_nan=False, description="applies while the percept is > above")
    at_least: float | None = Field(None, allow_inf_nan=False, description="applies while the percept is >= at_least")
    in_: list[float] | None = Field(
        None, alias="in", min_length=1, description="applies while the percept equals one of these values (codes)"
    )
    stoppable: StoppableConfig | None = Field(None, description="a stop before a point ahead is still possible")
    all: list[ConditionConfig] | None = Field(None, min_length=1, description="every sub-condition holds")
    any: list[ConditionConfig] | None = Field(None, min_length=1, description="some sub-condition holds")

    @model_validator(mode="before")
    @classmethod
    def _string_forms(cls, value: Any) -> Any:
        if value == "always":
            return {"always": True}
        if isinstance(value, str):
            raise ValueError(f"a condition is 'always' or a mapping (percept/below/above, all, any), got {value!r}")
        return value

    @field_validator("percept")
    @classmethod
    def _known_percept(cls, value: str | None) -> str | None:
        if value is not None:
            check_percept_name(value)
        return value

    @field_validator("always")
    @classmethod
    def _always_true(cls, value: bool | None) -> bool | None:
        if value is False:
            raise ValueError("'always: false' would never apply; give a condition instead")
        return value

    @model_validator(mode="after")
    def _one_form(self) -> ConditionConfig:
        tests = {"below": self.below, "above": self.above, "at_least": self.at_least, "in": self.in_}
        given = [k for k, v in tests.items() if v is not None]
        if self.percept is None and given:
            raise ValueError(f"'{given[0]}' needs a 'percept'")
        forms = [name for name in ("always", "percept", "stoppable", "all", "any") if getattr(self, name) is not None]
        if len(forms) != 1:
            raise ValueError(
                "a condition is exactly one of 'always', {percept, below/above/at_least/in}, {stoppable: {...}}, "
                f"{{all: [...]}}, {{any: [...]}}; got {', '.join(forms) or 'none of them'}"
            )
        if self.percept is not None:
            self._check_threshold(given)
        return self

    def _check_threshold(self, given: list[str]) -> None:
        if not given:
            raise ValueError(f"a threshold on {self.percept!r} needs 'below', 'above', 'at_least' or 'in'")
        if "in" in given and len(given) > 1:
            raise ValueError("'in' cannot be combined with 'below', 'above' or 'at_least'")
        if self.above is not None and self.at_least is not None:
            raise ValueError("give 'above' or 'at_least', not both")
        name, low = ("above", self.above) if self.above is not None else ("at_least", self.at_least)
        if self.below is not None and low is not None and not low < self.below:
            raise ValueError(f"'{name}' ({low}) must be less than 'below' ({self.below})")

    @model_serializer(mode="plain")
    def _compact(self) -> Any:
        """``always`` as the string, otherwise only the keys given (so a dumped config reads as written)."""
        if self.always:
            return "always"
        if self.all is not None:
            return {"all": [c._compact() for c in self.all]}
        if self.any is not None:
            return {"any": [c._compact() for c in self.any]}
        if self.stoppable is not None:
            return {"stoppable": self.stoppable.model_dump()}
        out: dict[str, Any] = {"percept": self.percept}
        for key, value in (("below", self.below), ("above", self.above), ("at_least", self.at_least), ("in", self.in_)):
            if value is not None:
                out[key] = value
        return out

    def percepts(self) -> tuple[str, ...]:
        """Every percept the condition reads, in first-use order."""
        if self.percept is not None:
            return (self.percept,)
        if self.stoppable is not None:
            return tuple(dict.fromkeys((self.stoppable.distance, self.stoppable.speed)))
        names: list[str] = []
        for sub in self.all or self.any or []:
            names += [n for n in sub.percepts() if n not in names]
        return tuple(names)


class Condition:
    """A condition bound to one percept order: ``condition(obs) -> bool`` on the full observation."""

    def __init__(self, config: ConditionConfig, percept_names: Sequence[str]) -> None:
        self.config = config
        names = list(percept_names)
        missing = [n for n in config.percepts() if n not in names]
        if missing:
            raise ValueError(
                f"reads percept {missing[0]!r}, which the environment does not provide; "
                f"its percepts are: {', '.join(names)}"
            )
        self._test = _compile(config, names)

    def __call__(self, observation) -> bool:
        values = observation.tolist() if isinstance(observation, np.ndarray) else list(observation)
        return self._test(values)


def _compile(config: ConditionConfig, names: list[str]):
    if config.always:
        return lambda values: True
    if config.stoppable is not None:
        return _compile_stoppable(config.stoppable, names)
    if config.percept is not None:
        return _compile_threshold(config, names.index(config.percept))
    parts = [_compile(c, names) for c in (config.all or config.any)]
    if config.all is not None:
        return lambda values: all(p(values) for p in parts)
    return lambda values: any(p(values) for p in parts)


def _compile_threshold(config: ConditionConfig, i: int):
    if config.in_ is not None:
        codes = frozenset(float(v) for v in config.in_)
        return lambda values: values[i] in codes
    high = np.inf if config.below is None else config.below
    if config.at_least is not None:
        floor = config.at_least
        return lambda values: floor <= values[i] < high
    low = -np.inf if config.above is None else config.above
    return lambda values: low < values[i] < high


def _compile_stoppable(config: StoppableConfig, names: list[str]):
    d, v, twice_braking = names.index(config.distance), names.index(config.speed), 2.0 * config.braking_ftps2
    return lambda values: values[d] - values[v] * values[v] / twice_braking >= 0.0


def compile_condition(config: ConditionConfig, percept_names: Sequence[str]) -> Condition:
    """``config`` bound to ``percept_names``; ValueError naming a percept the env lacks."""
    return Condition(config, percept_names)


ALWAYS = ConditionConfig.model_validate("always")
