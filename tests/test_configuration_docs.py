"""Every key of the experiment, reproduction and comparison models is documented."""

from pathlib import Path

import pytest
from pydantic import BaseModel

from lab.experiments.comparison import CompareConfig
from lab.experiments.reproduction import ReproduceConfig
from lab.run.experiment import ExperimentConfig

DOC = (Path(__file__).resolve().parents[1] / "docs" / "configuration.md").read_text()


#: keys documented through another row: the agent section by its `algorithm` key
ROW_OF = {"agent": "agent.algorithm"}


def keys(model: type[BaseModel], prefix: str = "", *, descend: bool = True) -> list[str]:
    """Dotted key paths of a model, descending into nested models when ``descend``."""
    out = []
    for name, field in model.model_fields.items():
        annotation = field.annotation
        if descend and isinstance(annotation, type) and issubclass(annotation, BaseModel):
            out += keys(annotation, f"{prefix}{name}.")
        else:
            out.append(prefix + name)
    return out


def documented(key: str) -> bool:
    return f"| `{ROW_OF.get(key, key)}` |" in DOC


@pytest.mark.parametrize(
    ("model", "descend"),
    # The comparison's `env` is an experiment's env section, documented as one row there.
    [(ExperimentConfig, True), (ReproduceConfig, True), (CompareConfig, False)],
)
def test_every_key_has_a_row(model, descend):
    missing = [key for key in keys(model, descend=descend) if not documented(key)]
    assert not missing, f"undocumented keys in docs/configuration.md: {missing}"


def test_the_check_can_fail():
    assert documented("budget.laps")
    assert not documented("budget.no_such_key") and not documented("no_such_key")
