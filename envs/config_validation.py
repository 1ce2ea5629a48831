"""A highway-env style config dict -> the env's typed settings model, or one ``ValueError`` line.

highway-env's ``configure()`` is ``dict.update``: a typo such as ``"speed_limt_ftps"`` is stored and
silently ignored. Here the merged dict is validated by the task's pydantic model
(``envs.env_config``) and pydantic's first error becomes one line naming the key, in the wording
users of these envs know (``config key 'zombies.count' must be >= 0 and <= 1000, got -1``). The
range text is read from the field's own constraints, so a bound is written once, in the model.
"""

from __future__ import annotations

import copy
import difflib
import types
import typing
from collections.abc import Mapping
from typing import Any, TypeVar

import annotated_types
from pydantic import BaseModel, ValidationError
from pydantic.fields import FieldInfo

from envs.quoting import cut, shown

Settings = TypeVar("Settings", bound=BaseModel)

_UNKNOWN_KEY_ERRORS = {"extra_forbidden", "invalid_key"}  # invalid_key: a key that is not a string
_RANGE_ERRORS = {"greater_than", "greater_than_equal", "less_than", "less_than_equal"}
_LENGTH_ERRORS = {"too_short", "too_long"}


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


def validated(model: type[Settings], config: object, owner: str) -> Settings:
    """``model.model_validate(config)``, or ValueError with one line naming the first bad key.

    ``owner`` (the env class name) is named in unknown-key messages.
    """
    if not isinstance(config, Mapping):
        raise ValueError(f"config must be a dict, got {shown(config)}")
    try:
        return model.model_validate(config)
    except ValidationError as error:
        raise ValueError(config_error_message(error, model, config, owner)) from None


def config_error_message(error: ValidationError, model: type[BaseModel], config: Mapping, owner: str) -> str:
    """pydantic's first error (an unknown key first, as it is the likeliest cause) as one line."""
    errors = error.errors()
    first = next((e for e in errors if e["type"] in _UNKNOWN_KEY_ERRORS), errors[0])
    kind, loc = first["type"], first["loc"]
    if kind == "value_error":  # a check across keys (model validator): its message names the key
        return str(first["ctx"]["error"])
    if kind in _UNKNOWN_KEY_ERRORS:
        return _unknown_key_message(model, loc, owner)
    path, field, item = _locate(model, loc)
    key = ".".join(path)
    whole = _value_at(config, path)
    if kind in _RANGE_ERRORS or kind == "finite_number":
        constraints = constraints_of(item_annotation(field.annotation)) if item else field.metadata
        wanted = range_text(constraints) if kind in _RANGE_ERRORS else "a finite number"
        if item:
            return f"config key '{key}': every value must be {wanted}, got {shown(first['input'])}"
        return f"config key '{key}' must be {wanted}, got {shown(first['input'])}"
    if kind in _LENGTH_ERRORS:
        return f"config key '{key}' must be {_length_text(field)}, got {shown(whole)}"
    return f"config key '{key}' must be {_expected(field.annotation)}, got {shown(whole)}"


def _unknown_key_message(model: type[BaseModel], loc: tuple, owner: str) -> str:
    path = [str(part) for part in loc[:-1] if isinstance(part, str)]
    for part in path:  # extra keys only occur in nested models, never inside lists
        model = bare_annotation(model.model_fields[part].annotation)
    prefix = "".join(f"{part}." for part in path)
    key = cut(str(loc[-1]))
    names = list(model.model_fields)
    message = f"unknown config key '{prefix}{key}' for {owner}"
    close = difflib.get_close_matches(key, names, n=1, cutoff=0.6)
    if close:
        return message + f"; did you mean '{prefix}{close[0]}'?"
    return message + f"; valid keys: {', '.join(prefix + name for name in names)}"


def _locate(model: type[BaseModel], loc: tuple) -> tuple[list[str], FieldInfo, bool]:
    """(key path, the field, whether the error is about one item of a list) for pydantic's ``loc``.

    Parts that are neither a field name nor a list index (the "int"/"float" tags of a number
    union) are skipped.
    """
    path: list[str] = []
    field: FieldInfo | None = None
    item = False
    current: Any = model
    for part in loc:
        if isinstance(part, int) and field is not None:
            item = True
        elif isinstance(current, type) and issubclass(current, BaseModel) and part in current.model_fields:
            field = current.model_fields[part]
            path.append(part)
            current = bare_annotation(field.annotation)
    assert field is not None, f"pydantic error outside any field: {loc}"
    return path, field, item


def _value_at(config: Mapping, path: list[str]) -> object:
    value: object = config
    for part in path:
        value = value[part] if isinstance(value, Mapping) else None
    return value


def bare_annotation(annotation: Any) -> Any:
    """The annotation without ``Annotated`` metadata and without ``None`` of an Optional."""
    while typing.get_origin(annotation) is typing.Annotated:
        annotation = typing.get_args(annotation)[0]
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if len(args) == 1:
            return bare_annotation(args[0])
        return typing.Union[tuple(bare_annotation(a) for a in args)]  # noqa: UP007 - a Union built at run time
    return annotation


def is_number(annotation: Any) -> bool:
    """True for the ``int | float`` of ``envs.env_config.Number`` (with or without metadata)."""
    bare = bare_annotation(annotation)
    return typing.get_origin(bare) in (typing.Union, types.UnionType) and set(typing.get_args(bare)) == {int, float}


def item_annotation(annotation: Any) -> Any:
    """The (still annotated) item type of a ``list[...]`` field."""
    return typing.get_args(bare_annotation(annotation))[0]


def constraints_of(annotation: Any) -> list:
    """The annotated-types constraints (Gt, Le, ...) written on an ``Annotated`` type."""
    found: list = []
    while typing.get_origin(annotation) is typing.Annotated:
        annotation, *metadata = typing.get_args(annotation)
        for entry in metadata:
            if isinstance(entry, FieldInfo):
                found += entry.metadata
            elif isinstance(entry, annotated_types.BaseMetadata):
                found.append(entry)
    return found


def range_text(constraints: list) -> str:
    """``> 0 and <= 131.234``: the lower bound first, as the bounds read."""
    low, high = [], []
    for c in constraints:
        if isinstance(c, annotated_types.Gt):
            low.append(f"> {c.gt:g}")
        elif isinstance(c, annotated_types.Ge):
            low.append(f">= {c.ge:g}")
        elif isinstance(c, annotated_types.Lt):
            high.append(f"< {c.lt:g}")
        elif isinstance(c, annotated_types.Le):
            high.append(f"<= {c.le:g}")
    return " and ".join(low + high)


def _length_text(field: FieldInfo) -> str:
    lengths = {type(c): c for c in field.metadata}
    low = getattr(lengths.get(annotated_types.MinLen), "min_length", 0)
    high = getattr(lengths.get(annotated_types.MaxLen), "max_length", None)
    noun = _expected(field.annotation).removeprefix("a list of ")
    if low == high:
        return f"a list of {low} {noun}"
    if low == 1 and high is None:
        return f"a non-empty list of {noun}"
    return f"a list of {low}..{'' if high is None else high} {noun}"


def _expected(annotation: Any) -> str:
    """What a value of this field must be, as the messages say it ("a number", "a list of names")."""
    bare = bare_annotation(annotation)
    if bare is bool:
        return "true or false"
    if bare is int:
        return "an integer"
    if is_number(bare):
        return "a number"
    if isinstance(bare, type) and issubclass(bare, BaseModel):
        return "a dict" + (" or null" if type(None) in typing.get_args(annotation) else "")
    if typing.get_origin(bare) is typing.Literal:
        return "one of " + ", ".join(repr(v) for v in typing.get_args(bare))
    if typing.get_origin(bare) is list:
        return "a list of names" if bare_annotation(item_annotation(bare)) is str else "a list of numbers"
    raise AssertionError(f"no message wording for config annotation {annotation!r}")  # a new kind of field
