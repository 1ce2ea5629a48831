"""Errors that are the user's to fix, and the one wording of every config error.

The CLI prints a :class:`UserError` as one line and exits with status 2. A config error reads the
same whichever door the value came in by (a constructor keyword, ``gym.make(..., config=)``, a
YAML file, ``--set``, a server hello): the key path as the user wrote it, then what it must be
(read off the field's own constraints, so a bound is written once, in the model), then the value::

    agent.alpha must be in (0, 1], got 1.5
    zombies.count must be an integer in [0, 1000], got -1
    agent.alpah is an unknown key; did you mean 'alpha'?

A file or door in front (``accel.yaml: ``) names where the value was written.
"""

from __future__ import annotations

import difflib
import math
import types
import typing
from typing import Any

import annotated_types
import pydantic
from pydantic import BaseModel, ConfigDict
from pydantic.fields import FieldInfo
from pydantic_core import PydanticCustomError

#: longest quotation of user input inside an error message (an alias bomb's value can be megabytes)
MAX_QUOTED = 200

#: a message starting with one of these reads on from the key ("agent.alpha must be ..."); any other
#: after a colon ("agent.discretizer: percept 'speed' ...")
PREDICATE_STARTS = ("must ", "is ", "are ", "has ", "lists ", "needs ", "gives ", "(")


def _cut(text: str, limit: int = 80) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def short_repr(value: object, limit: int = MAX_QUOTED) -> str:
    """``repr(value)`` cut to ``limit`` characters, for quoting user input in one-line errors.

    Never raises: an int too long for ``repr`` (Python refuses more than 4300 decimal digits; YAML
    hex literals have no such limit) is described by its size instead.
    """
    try:
        text = repr(value)
    except ValueError:
        return f"<an integer of {value.bit_length() if isinstance(value, int) else '?'} bits>"
    except RecursionError:
        return f"<a {type(value).__name__} nested too deeply to show>"
    text = " ".join(text.split())  # one line, whatever the value holds
    return text if len(text) <= limit else text[: limit - 3] + "..."


class UserError(Exception):
    """A mistake in the user's input (a config file, a path, a command-line value).

    The command line prints ``icarus: error: <message>`` and exits with status 2, without a
    traceback; library callers get an ordinary exception.
    """


class ConfigError(UserError, ValueError):
    """An invalid configuration: names the file (if any) and the key path of the bad value.

    ``message`` is what is wrong with the key: a predicate (``must be >= 0, got -1``) reads on from
    the key, any other sentence follows it after a colon.
    """

    def __init__(self, message: str, *, key: str | None = None, source: str | None = None) -> None:
        self.key = key
        self.source = source
        self.detail = message
        where = f"{source}: " if source else ""
        if key:
            where += f"{key} " if message.startswith(PREDICATE_STARTS) else f"{key}: "
        super().__init__(where + message)

    def within(self, prefix: str = "", source: str | None = None) -> ConfigError:
        """The same error with its key under ``prefix`` (``env.config``) and naming ``source``."""
        key = ".".join(part for part in (prefix, self.key) if part) or None
        return ConfigError(self.detail, key=key, source=source if source is not None else self.source)


# ---------------------------------------------------------------------------------------------
# the config types every package shares


class StrictModel(BaseModel):
    """The base of every config model: unknown keys refused, defaults validated, values frozen,
    and no NaN or infinity in a float."""

    model_config = ConfigDict(extra="forbid", validate_default=True, frozen=True, allow_inf_nan=False)


def _plain_real(value: object) -> object:
    """NumPy scalars as Python numbers; a bool, a string, NaN, an infinity and an int beyond float
    range refused. An int stays an int (arithmetic on it is exactly the caller's)."""
    if isinstance(value, bool) or type(value).__name__ == "bool_":  # np.bool_ without importing numpy
        raise PydanticCustomError("float_type", "Input should be a number")
    if hasattr(value, "dtype") and getattr(value, "shape", None) == ():  # a NumPy scalar
        value = value.item()
    if isinstance(value, int | float):
        try:
            finite = math.isfinite(value)
        except OverflowError:  # an int too large for a float
            finite = False
        if not finite:
            raise PydanticCustomError("finite_number", "Input should be a finite number")
    return value


def _plain_integer(value: object) -> object:
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        raise PydanticCustomError("int_type", "Input should be an integer")
    if hasattr(value, "dtype") and getattr(value, "shape", None) == () and value.dtype.kind in "iu":
        return int(value)
    return value


Real = typing.Annotated[pydantic.StrictInt | pydantic.StrictFloat, pydantic.BeforeValidator(_plain_real)]
"""A finite int or float (NumPy scalars accepted; bool, str, NaN and infinities refused), kept as given."""

Integer = typing.Annotated[pydantic.StrictInt, pydantic.BeforeValidator(_plain_integer)]
"""A whole number (NumPy integers accepted; bool, 2.0 and "3" refused)."""


# ---------------------------------------------------------------------------------------------
# the one formatter of pydantic's reports

_RANGE_ERRORS = {"greater_than", "greater_than_equal", "less_than", "less_than_equal"}
_UNKNOWN_KEY_ERRORS = {"extra_forbidden", "invalid_key"}


def validate_model(model_cls, data, *, source: str | None = None, prefix: str = ""):
    """``model_cls.model_validate(data)``, raising :class:`ConfigError` instead of pydantic's error."""
    try:
        return model_cls.model_validate(data)
    except pydantic.ValidationError as error:
        raise config_error(error, model_cls, source=source, prefix=prefix) from None


def config_error(
    error: pydantic.ValidationError, model: type[BaseModel], *, source: str | None = None, prefix: str = ""
) -> ConfigError:
    """pydantic's first error (an unknown key first: the likeliest cause) as one :class:`ConfigError`.

    ``prefix`` is the dotted path of the validated mapping inside what the user wrote (``"agent"``).
    """
    errors = error.errors()
    first = next((e for e in errors if e["type"] in _UNKNOWN_KEY_ERRORS), errors[0])
    place = _locate(model, first["loc"])
    parts = [prefix] if prefix else []
    parts += place.path
    message = _message(first, place)
    cause = (first.get("ctx") or {}).get("error")
    if isinstance(cause, ConfigError):
        if cause.key:
            parts.append(cause.key)
        message = cause.detail
    return ConfigError(message, key=".".join(parts) or None, source=source)


class _Place:
    """Where in a model an error's ``loc`` points: the key path and the type written there."""

    def __init__(self) -> None:
        self.path: list[str] = []
        self.annotation: Any = None
        self.metadata: list = []
        self.model: Any = None  # the model the last key belongs to (for the allowed keys)
        self.dict_key: Any = None  # the annotation of a dict's keys, for an error about a key
        self.container: Any = None  # the list or dict the last key is an item of


def _locate(model: type[BaseModel], loc: tuple) -> _Place:
    place = _Place()
    place.annotation = model
    for part in loc:
        bare = bare_annotation(place.annotation)
        if part == "[key]":
            args = typing.get_args(bare_annotation(place.container))
            place.dict_key = args[0] if args else Any
            continue
        member = _union_member(place.annotation, part)
        if member is not None:  # a tagged union's tag (``uniform``), not a key
            place.annotation, place.metadata = member, constraints_of(member)
            continue
        if _is_model(bare):
            field = _field(bare, part)
            place.model = bare
            if field is None:
                if not isinstance(part, str) or part not in _TAGS:
                    place.path.append(_cut(str(part)))
                    place.annotation, place.metadata = Any, []
                continue
            place.path.append(str(part))
            place.annotation, place.metadata = field.annotation, list(field.metadata)
        elif typing.get_origin(bare) in (list, tuple, dict) and isinstance(part, int | str) and part not in _TAGS:
            place.path.append(str(part))
            place.container = bare
            args = typing.get_args(bare)
            item = args[-1] if args else Any
            place.annotation, place.metadata = _split_annotated(item)
            place.model = None
    return place


#: loc parts pydantic adds for a union's members and for validator wrappers, not keys
_TAGS = {"int", "float", "str", "bool", "list", "dict", "none"}


def _union_member(annotation: Any, part: object) -> Any:
    """The member of a tagged union (``Tag("uniform")``) that ``part`` names, else None."""
    while typing.get_origin(annotation) is typing.Annotated:
        annotation = typing.get_args(annotation)[0]
    if typing.get_origin(annotation) not in (typing.Union, types.UnionType) or not isinstance(part, str):
        return None
    for member in typing.get_args(annotation):
        for entry in getattr(member, "__metadata__", ()):
            if getattr(entry, "tag", None) == part:
                return member
    return None


def _is_model(annotation: Any) -> bool:
    return isinstance(annotation, type) and issubclass(annotation, BaseModel)


def _field(model: type[BaseModel], name: object) -> FieldInfo | None:
    """``model``'s field ``name``, or a subclass's (a list of a base model holds its subclasses)."""
    for field_name, field in model.model_fields.items():
        if name in (field_name, field.alias):
            return field
    for subclass in model.__subclasses__():
        found = _field(subclass, name)
        if found is not None:
            return found
    return None


def _split_annotated(annotation: Any) -> tuple[Any, list]:
    """(the type, its constraints) of an ``Annotated`` item type such as ``SpeedFtps``."""
    return annotation, constraints_of(annotation)


def _message(error: dict, place: _Place) -> str:
    kind = error["type"]
    if kind in _UNKNOWN_KEY_ERRORS or (place.dict_key is not None and kind == "literal_error"):
        return _unknown_key(place)
    if kind == "missing":
        return "is missing (a required key)"
    if kind in ("value_error", "assertion_error") or kind not in _KNOWN_KINDS:
        return error["msg"].removeprefix("Value error, ").removeprefix("Assertion failed, ")
    wanted = requirement(place.annotation, place.metadata, ranges_only=kind in _RANGE_ERRORS)
    return f"must be {wanted}, got {short_repr(error.get('input'))}"


_KNOWN_KINDS = _RANGE_ERRORS | {
    "finite_number", "float_type", "float_parsing", "int_type", "int_parsing", "int_from_float", "bool_type",
    "bool_parsing", "string_type", "literal_error", "too_short", "too_long", "list_type", "dict_type",
    "model_type", "model_attributes_type", "union_tag_invalid", "union_tag_not_found", "enum", "tuple_type",
    "is_instance_of", "none_required", "greater_than", "multiple_of",
}  # fmt: skip


def _unknown_key(place: _Place) -> str:
    name = place.path[-1] if place.path else ""
    if place.dict_key is not None:
        allowed = [str(a) for a in typing.get_args(bare_annotation(place.dict_key))]
    elif place.model is not None:
        allowed = [field.alias or key for key, field in place.model.model_fields.items()]
    else:
        allowed = []
    close = difflib.get_close_matches(name, allowed, n=1, cutoff=0.6)
    if close:
        return f"is an unknown key; did you mean {close[0]!r}?"
    return "is an unknown key" + (f"; allowed keys: {', '.join(allowed)}" if allowed else "")


# ---------------------------------------------------------------------------------------------
# a field's requirement in words (also the docs table's "bounds")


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


def is_optional(annotation: Any) -> bool:
    return type(None) in typing.get_args(annotation)


def is_number(annotation: Any) -> bool:
    """True for :data:`Real` (``int | float``) and ``float``, with or without metadata."""
    bare = bare_annotation(annotation)
    return bare is float or (
        typing.get_origin(bare) in (typing.Union, types.UnionType) and set(typing.get_args(bare)) == {int, float}
    )


def item_annotation(annotation: Any) -> Any:
    """The (still annotated) item type of a ``list[...]`` field (the value type of a ``dict``)."""
    args = typing.get_args(bare_annotation(annotation))
    return args[-1] if args else Any


def constraints_of(annotation: Any) -> list:
    """The annotated-types constraints (Gt, Le, MinLen, ...) written on an ``Annotated`` type."""
    found: list = []
    while typing.get_origin(annotation) is typing.Annotated:
        annotation, *metadata = typing.get_args(annotation)
        for entry in metadata:
            if isinstance(entry, FieldInfo):
                found += entry.metadata
            elif isinstance(entry, annotated_types.BaseMetadata):
                found.append(entry)
    return found


def _number(value: float) -> str:
    if isinstance(value, int) or (float(value).is_integer() and abs(value) < 1e15):
        return str(int(value))
    return f"{value:g}"


def range_text(constraints: list) -> str:
    """``in (0, 1]`` for two bounds, ``>= 0`` for one, "" for none, read off Gt/Ge/Lt/Le."""
    low = high = None
    for c in constraints:
        if isinstance(c, annotated_types.Gt):
            low = ("(", ">", c.gt)
        elif isinstance(c, annotated_types.Ge):
            low = ("[", ">=", c.ge)
        elif isinstance(c, annotated_types.Lt):
            high = (")", "<", c.lt)
        elif isinstance(c, annotated_types.Le):
            high = ("]", "<=", c.le)
    if low and high:
        return f"in {low[0]}{_number(low[2])}, {_number(high[2])}{high[0]}"
    if low or high:
        bound = low or high
        return f"{bound[1]} {_number(bound[2])}"
    return ""


def _length_text(constraints: list) -> str:
    lengths = {type(c): c for c in constraints}
    low = getattr(lengths.get(annotated_types.MinLen), "min_length", 0)
    high = getattr(lengths.get(annotated_types.MaxLen), "max_length", None)
    if low == high:
        return f"a list of {low}"
    if low == 1 and high is None:
        return "a non-empty list of"
    if low or high is not None:
        return f"a list of {low}..{'' if high is None else high}"
    return "a list of"


def _plural(annotation: Any) -> str:
    bare = bare_annotation(annotation)
    if bare is bool:
        return "booleans"
    if bare is int:
        return "integers"
    if is_number(bare):
        return "numbers"
    if bare is str:
        return "names"
    if _is_model(bare) or typing.get_origin(bare) is dict:
        return "mappings"
    return "values"


def requirement(annotation: Any, constraints: list | None = None, *, ranges_only: bool = False) -> str:
    """What a value written here must be: ``in (0, 1]``, ``an integer >= 0``, ``one of 'a', 'b'``,
    ``a list of 2 numbers, each in [0, 1]``. ``ranges_only``: a number's bounds without its type
    (the value is a number; its size is wrong)."""
    constraints = list(constraints or []) + constraints_of(annotation)
    bare = bare_annotation(annotation)
    bounds = range_text(constraints)
    if bare is bool:
        text = "true or false"
    elif bare is int:
        text = " ".join(["an integer", bounds]).strip()
    elif is_number(bare):
        text = bounds if ranges_only and bounds else " ".join(["a finite number", bounds]).strip()
    elif bare is str:
        text = "a string"
    elif typing.get_origin(bare) is typing.Literal:
        text = "one of " + ", ".join(repr(v) for v in typing.get_args(bare))
    elif _is_model(bare) or typing.get_origin(bare) is dict:
        text = "a mapping"
    elif typing.get_origin(bare) in (list, tuple):
        item = item_annotation(bare)
        text = f"{_length_text(constraints)} {_plural(item)}"
        each = range_text(constraints_of(item))
        if each:
            text += f", each {each}"
    elif typing.get_origin(bare) in (typing.Union, types.UnionType):
        text = " or ".join(requirement(member) for member in typing.get_args(bare))
    else:
        text = "a valid value"
    return text + (" or null" if is_optional(annotation) and not ranges_only else "")
