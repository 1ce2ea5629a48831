"""Errors that are the user's to fix: the CLI prints them as one line and exits with status 2."""

from __future__ import annotations

#: longest quotation of user input inside an error message (an alias bomb's value can be megabytes)
MAX_QUOTED = 200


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
    return text if len(text) <= limit else text[: limit - 3] + "..."


class UserError(Exception):
    """A mistake in the user's input (a config file, a path, a command-line value).

    The command line prints ``icarus: error: <message>`` and exits with status 2, without a
    traceback; library callers get an ordinary exception.
    """


class ConfigError(UserError, ValueError):
    """An invalid configuration: names the file (if any) and the key path of the bad value."""

    def __init__(self, message: str, *, key: str | None = None, source: str | None = None) -> None:
        self.key = key
        self.source = source
        self.detail = message
        where = ""
        if source:
            where += f"{source}: "
        if key:
            where += f"{key}: "
        super().__init__(where + message)


def config_error_from_validation(
    error: pydantic.ValidationError,  # noqa: F821 - imported lazily by callers
    *,
    source: str | None = None,
    prefix: str = "",
) -> ConfigError:
    """Turn pydantic's report into one :class:`ConfigError` naming the first bad key path.

    ``prefix`` is the dotted path of the validated mapping inside the whole file (``"agent"``),
    so the message reads ``accel.yaml: agent.alpha: Input should be less than or equal to 1``.
    Unknown keys get pydantic's ``Extra inputs are not permitted`` replaced by a plain
    ``unknown key`` plus the allowed names.
    """
    first = error.errors()[0]
    parts = [prefix] if prefix else []
    parts += [str(p) for p in first["loc"]]
    key = ".".join(parts) if parts else None
    if first["type"] == "extra_forbidden":
        message = "unknown key"
        allowed = _allowed_keys(error, first["loc"][:-1])
        if allowed:
            import difflib

            close = difflib.get_close_matches(str(first["loc"][-1]), allowed, n=1)
            if close:
                message += f" (did you mean {close[0]!r}?)"
            message += "; allowed keys: " + ", ".join(sorted(allowed))
    else:
        message = first["msg"]
        if "input" in first and not isinstance(first["input"], dict):
            message += f" (got {short_repr(first['input'])})"
    count = error.error_count()
    if count > 1:
        message += f" [and {count - 1} more error{'s' if count > 2 else ''}]"
    return ConfigError(message, key=key, source=source)


def _allowed_keys(error, loc) -> list[str]:
    """Field names of the model at ``loc`` inside the model that raised ``error``."""
    import typing

    model = getattr(error, "_icarus_model", None)
    if model is None:
        return []
    for part in loc:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(str(part))
        if field is None:
            return []
        annotation = field.annotation
        candidates = [annotation, *typing.get_args(annotation)]
        model = next((c for c in candidates if isinstance(c, type) and hasattr(c, "model_fields")), None)
        if model is None:
            return []
    return [field.alias or name for name, field in model.model_fields.items()]


def validate_model(model_cls, data, *, source: str | None = None, prefix: str = ""):
    """``model_cls.model_validate(data)``, raising :class:`ConfigError` instead of pydantic's error."""
    import pydantic

    try:
        return model_cls.model_validate(data)
    except pydantic.ValidationError as error:
        error._icarus_model = model_cls
        raise config_error_from_validation(error, source=source, prefix=prefix) from None
