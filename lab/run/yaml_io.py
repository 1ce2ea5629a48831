"""YAML reading that treats ``1e5`` as a number, and writing of resolved configs.

PyYAML implements YAML 1.1, whose float pattern needs a dot and a signed exponent, so ``1e5`` and
``5e-4`` load as strings. The loader here adds the YAML 1.2 float pattern (the fix PyYAML's own
issue tracker recommends), so numbers in config files read as users expect.

Aliases (``*learner``) are allowed, but a document may not grow by more than
:data:`MAX_ALIAS_EXPANSION` values when its aliases are expanded: a "billion laughs" (nested lists
of aliases of lists) is refused before anything is built from it, where it used to fill the memory
or print a half-megabyte error line. Every YAML file of the project (experiment, comparison and
reproduction files, ``--set`` values) is read here.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from icarus_common.errors import ConfigError, short_repr

#: how many values expanding its aliases may add to a document (a real config adds a few dozen)
MAX_ALIAS_EXPANSION = 10_000

#: longest config file read (the largest shipped config is under 10 KB; a street of 12,000 segments
#: written out is about 1 MiB, the server's hello limit)
MAX_CONFIG_BYTES = 2**20


#: Python's limit on decimal digits in int("..."), applied to hex/octal/binary literals too (a longer
#: integer cannot even be printed in an error message or written back to config.yaml)
MAX_INT_DIGITS = 4300


class ConfigLoader(yaml.SafeLoader):
    """SafeLoader that also resolves YAML 1.2 floats such as ``1e5``, ``5e-4`` and ``.5``."""

    def construct_yaml_int(self, node: yaml.ScalarNode) -> int:
        value = super().construct_yaml_int(node)
        if value.bit_length() > MAX_INT_DIGITS * 3.32:  # more than ~4300 decimal digits
            raise _HugeInteger
        return value


class _HugeInteger(ValueError):
    pass


ConfigLoader.add_constructor("tag:yaml.org,2002:int", ConfigLoader.construct_yaml_int)


ConfigLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def _check_aliases(root: yaml.Node, source: str) -> None:
    """Refuse a node graph whose expansion (aliases followed) adds more than MAX_ALIAS_EXPANSION
    nodes, or that contains itself (a recursive alias). Linear in the number of distinct nodes."""
    expanded: dict[int, int] = {}  # id(node) -> its size with aliases expanded
    unique = 0
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    open_nodes: set[int] = set()
    while stack:
        node, children_done = stack.pop()
        key = id(node)
        if children_done:
            open_nodes.discard(key)
            expanded[key] = 1 + sum(expanded[id(child)] for child in _children(node))
            continue
        if key in expanded:
            continue
        if key in open_nodes:
            mark = node.start_mark
            raise ConfigError(
                f"a recursive alias (line {mark.line + 1}, column {mark.column + 1}): a value may not contain itself",
                source=source,
            )
        unique += 1
        open_nodes.add(key)
        stack.append((node, True))
        for child in _children(node):
            if id(child) in open_nodes:
                mark = child.start_mark
                raise ConfigError(
                    f"a recursive alias (line {mark.line + 1}, column {mark.column + 1}): a value may not contain "
                    "itself",
                    source=source,
                )
            if id(child) not in expanded:
                stack.append((child, False))
    added = expanded[id(root)] - unique
    if added > MAX_ALIAS_EXPANSION:
        raise ConfigError(
            f"its aliases expand to {expanded[id(root)]} values, {added} more than written; at most "
            f"{MAX_ALIAS_EXPANSION} more are allowed (a YAML alias bomb?)",
            source=source,
        )


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    if isinstance(node, yaml.MappingNode):
        return [item for pair in node.value for item in pair]
    return []


def load_yaml_text(text: str, *, source: str = "<string>") -> Any:
    loader = None
    try:
        loader = ConfigLoader(text)  # inside the try: the reader refuses control characters at once
        node = loader.get_single_node()
        if node is None:
            return None
        _check_aliases(node, source)
        return loader.construct_document(node)
    except yaml.reader.ReaderError as error:
        raise ConfigError(
            f"not valid YAML (character {error.position + 1}): the control character "
            f"#x{error.character if isinstance(error.character, int) else 0:04x} is not allowed in a config",
            source=source,
        ) from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        problem = getattr(error, "problem", None) or str(error)
        raise ConfigError(f"not valid YAML{where}: {short_repr(problem)[1:-1]}", source=source) from None
    except ConfigError:
        raise
    except RecursionError:
        raise ConfigError("not valid YAML: nested too deeply", source=source) from None
    except ValueError as error:
        if isinstance(error, _HugeInteger) or "integer string conversion" in str(error):  # int("...") limit
            raise ConfigError(
                "not valid YAML: an integer of more than 4300 digits (no config value needs one)", source=source
            ) from None
        raise ConfigError(f"not valid YAML: {short_repr(str(error))[1:-1]}", source=source) from None
    finally:
        if loader is not None:
            loader.dispose()


def load_yaml_file(path: str | Path) -> Any:
    """A config file's YAML, read up to :data:`MAX_CONFIG_BYTES` (``/dev/zero`` is refused, not read to
    the end of the memory)."""
    path = Path(path)
    try:
        with path.open("rb") as file:
            data = file.read(MAX_CONFIG_BYTES + 1)
        if len(data) > MAX_CONFIG_BYTES:
            raise ConfigError(
                f"is larger than {MAX_CONFIG_BYTES // 2**20} MiB; a config file is a few KB", source=str(path)
            )
        text = data.decode("utf-8")
    except FileNotFoundError:
        raise ConfigError("no such file", source=str(path)) from None
    except IsADirectoryError:
        raise ConfigError("is a folder, not a config file", source=str(path)) from None
    except (OSError, UnicodeDecodeError) as error:
        raise ConfigError(f"cannot be read: {error}", source=str(path)) from None
    return load_yaml_text(text, source=str(path))


def parse_scalar(text: str) -> Any:
    """A ``--set`` value, read with the same rules as a value in a config file."""
    return load_yaml_text(text, source="--set")


def dump_yaml(data: Any) -> str:
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
