"""docs/configuration.md against the schemas: every key has a row, every row is a key, plain defaults match.

Each file kind's section of the page is checked against its pydantic model, so a key added, renamed
or re-defaulted in the code fails here until the page says so; the `agent.algorithm` row and the
agent-section list name exactly the algorithms the runner registers.
"""

import math
import re
from pathlib import Path

import pytest
from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from lab.experiments.comparison import CompareConfig, MethodSection
from lab.experiments.reproduction import AblationConfig, ReproduceConfig
from lab.experiments.tuning import SearchRange, TuneSection
from lab.run.algorithms import REGISTRY
from lab.run.experiment import BASE_KEY, ExperimentConfig

DOC = (Path(__file__).resolve().parents[1] / "docs" / "configuration.md").read_text()


def sections(text: str) -> dict[str, str]:
    """Heading (``## ...``) -> the text below it."""
    parts = re.split(r"^## (.+)$", text, flags=re.M)
    return dict(zip(parts[1::2], parts[2::2]))


def rows(section: str) -> dict[str, str]:
    """Key -> default cell of a section's `| `key` | default | meaning |` rows."""
    return {m[1]: m[2].strip() for m in re.finditer(r"^\| `([^`]+)` \| ([^|]*) \|", section, flags=re.M)}


def keys(model: type[BaseModel], prefix: str = "", *, descend: bool = True) -> dict[str, object]:
    """Dotted key paths of a model -> their field, descending into nested models when ``descend``."""
    out = {}
    for name, field in model.model_fields.items():
        annotation = field.annotation
        if descend and isinstance(annotation, type) and issubclass(annotation, BaseModel):
            out |= keys(annotation, f"{prefix}{name}.")
        else:
            out[prefix + name] = field
    return out


def section_named(start: str) -> str:
    (text,) = [body for heading, body in sections(DOC).items() if heading.startswith(start)]
    return text


#: each section of the page: its heading's start, the models it documents with their key prefixes,
#: and the rows it may have that are not model fields (with the reason)
SECTIONS = {
    "Experiment files": (
        [(ExperimentConfig, "", True)],
        {BASE_KEY: "read before validation (lab/run/experiment.py)", "agent.algorithm": "the agent section's key"},
    ),
    "Reproduction files": ([(ReproduceConfig, "", True)], {}),
    "Comparison files": ([(CompareConfig, "", False), (MethodSection, "methods.NAME.", False)], {}),
    "Tune files": ([(SearchRange, "search.KEY.", False), (TuneSection, "tune.", False)], {}),
    "Ablation files": ([(AblationConfig, "", True)], {}),
}
#: model keys documented through another row
ROW_OF = {"agent": "agent.algorithm"}


def model_keys(start: str) -> dict[str, object]:
    models, _ = SECTIONS[start]
    out = {}
    for model, prefix, descend in models:
        out |= keys(model, prefix, descend=descend)
    return out


def plain_default(field) -> str | None:
    """How the page writes ``field``'s default, or ``None`` when it is not a plain value the page can spell."""
    if field.is_required():
        return "(required)"
    if field.default_factory is list:
        return "`[]`"
    if field.default_factory is dict:
        return "`{}`"
    default = field.default
    if default is PydanticUndefined or field.default_factory is not None:
        return None
    if default is None:
        return "—"
    if isinstance(default, bool):
        return "true" if default else "false"
    if isinstance(default, str):
        return f"`{default}`"
    if isinstance(default, int | float):
        return repr(default)
    return None


def same_default(documented: str, expected: str) -> bool:
    try:
        return math.isclose(float(documented), float(expected))
    except ValueError:
        return documented == expected


@pytest.mark.parametrize("start", list(SECTIONS))
def test_every_key_has_a_row(start):
    documented = rows(section_named(start))
    missing = [key for key in model_keys(start) if ROW_OF.get(key, key) not in documented]
    assert not missing, f"undocumented keys in docs/configuration.md ({start}): {missing}"


@pytest.mark.parametrize("start", list(SECTIONS))
def test_every_row_is_a_key(start):
    extra = SECTIONS[start][1]
    stale = [key for key in rows(section_named(start)) if key not in model_keys(start) and key not in extra]
    assert not stale, f"rows in docs/configuration.md ({start}) that are no key of the model: {stale}"


@pytest.mark.parametrize("start", list(SECTIONS))
def test_plain_defaults_are_the_models(start):
    documented = rows(section_named(start))
    wrong = {}
    for key, field in model_keys(start).items():
        expected = plain_default(field)
        if expected is not None and key in documented and not same_default(documented[key], expected):
            wrong[key] = (documented[key], expected)
    assert not wrong, f"docs/configuration.md ({start}): documented vs model default: {wrong}"


def test_the_algorithm_row_and_the_agent_sections_name_every_registered_algorithm():
    meaning = re.search(r"^\| `agent\.algorithm` \| [^|]* \| ([^|]*) \|", DOC, flags=re.M)[1]
    names = re.findall(r"`([a-z_]+)`", meaning.split(";")[0])
    assert sorted(names) == sorted(REGISTRY)
    listed = re.findall(r"^- `algorithm: ([a-z_]+)`", DOC, flags=re.M)
    assert sorted(listed) == sorted(REGISTRY)


def test_the_page_names_every_kind_of_file():
    assert DOC.startswith("# Configuration files\n\nFive kinds of YAML file: ")
    assert [heading.split(" (")[0] for heading in sections(DOC)] == [
        "Experiment files",
        "Reproduction files",
        "Comparison files",
        "Tune files",
        "Ablation files",
    ]


def test_the_checks_can_fail():
    documented = rows(section_named("Experiment files"))
    assert "budget.laps" in documented and "budget.no_such_key" not in documented
    seeds = CompareConfig.model_fields["seeds"]
    assert plain_default(seeds) == "10" and not same_default("12", plain_default(seeds))
    assert plain_default(CompareConfig.model_fields["reference"]) == "`rule_based`"
    assert plain_default(MethodSection.model_fields["experiment"]) == "(required)"
    assert plain_default(MethodSection.model_fields["set"]) == "`[]`"
    assert rows("| `a` | 1 | x |\n| `b.c` | — | y |\n") == {"a": "1", "b.c": "—"}
