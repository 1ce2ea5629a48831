"""docs/environment.md's config table is the one generated from the env config models, a row per key."""

import pytest

from tools.config_table import DOC, TASKS, config_fields, updated

TEXT = DOC.read_text()


def documented(key: str) -> bool:
    return f"| `{key}` |" in TEXT


@pytest.mark.parametrize("env_id", TASKS)
def test_every_config_key_has_a_row(env_id):
    missing = [key for key, _ in config_fields(TASKS[env_id]) if not documented(key)]
    assert not missing, f"undocumented config keys of {env_id} in docs/environment.md: {missing}"


def test_the_table_is_the_generated_one():
    assert updated(TEXT) == TEXT, "docs/environment.md's config table is stale: run python -m tools.config_table"


def test_the_checks_can_fail():
    assert documented("zombies.count") and documented("lanes_count")
    assert not documented("zombies.no_such_key") and not documented("zombies")
    assert updated(TEXT.replace("| `10` |", "| `11` |", 1)) != TEXT.replace("| `10` |", "| `11` |", 1)
