"""The active-perception comparison: a method may drive its own variant of the shared task, and the
looking report counts requests by situation."""

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from lab.cli import main
from lab.experiments.active_perception.report import SITUATIONS, looking, markdown, summarise
from lab.experiments.comparison import load_compare_config

ROOT = Path(__file__).resolve().parents[3]
SHIPPED = ROOT / "configs" / "compare_active_perception.yaml"


def test_the_shipped_comparison_gives_the_active_methods_their_own_env():
    config, methods = load_compare_config(SHIPPED)
    assert config.seeds == 10 and config.env.id == "pharos-multilane-v1"
    assert methods["icarus_passive"]["env"]["id"] == methods["rule_based"]["env"]["id"] == "pharos-multilane-v1"
    for name in ("icarus_active_suppress", "icarus_active_no_suppression"):
        assert methods[name]["env"]["id"] == "pharos-multilane-active-v0"
        assert methods[name]["budget"] == {"timesteps": config.budget_timesteps}
    assert methods["icarus_active_no_suppression"]["agent"]["aliasing"] == "none"


def test_the_reference_may_not_change_the_task(tmp_path, capsys):
    text = SHIPPED.read_text().replace(
        "    experiment: rule_based_multilane.yaml",
        "    experiment: rule_based_multilane.yaml\n    env: {id: pharos-multilane-active-v0, config: {}}",
    )
    path = tmp_path / "c.yaml"
    path.write_text(text.replace("experiment: ", f"experiment: {ROOT / 'configs'}/"))
    assert main(["compare", str(path)]) == 2
    assert "the reference 'rule_based' drives the shared env section" in capsys.readouterr().err


class LookAheadThenDrive:
    """Requests ahead_own_lane once per decision, then accelerates at 10 ft/s^2 in its lane."""

    def predict(self, obs, deterministic=True):
        return (21 if obs[-1] == 0 else 3 + 2), None  # 5 = encode_command(10, "keep")


def test_looking_counts_one_request_per_decision_in_every_situation():
    env = gym.make("pharos-multilane-active-v0")
    seen = looking(LookAheadThenDrive(), env, [0])
    assert seen["requests_per_decision"] == 1.0
    assert sum(seen["decisions"].values()) > 20
    for s in SITUATIONS:
        if seen["decisions"][s]:
            assert seen["request_rate"][s]["ahead_own_lane"] == 1.0
            assert seen["request_rate"][s]["ahead_left"] == 0.0
    row = {"method": "m", "seed": 0, "states_visited": 7, "table_states": 9, **seen}
    summary = {"laps_per_run": 1, "close_ahead_ft": 100.0, "methods": summarise([row])}
    assert summary["methods"]["m"]["requests_per_decision"] == pytest.approx(1.0)
    assert "| m | 1 | 7 (of 9) | n/a | 1.00 |" in markdown(summary)
    assert np.isclose(sum(summary["methods"]["m"]["decisions"].values()), sum(seen["decisions"].values()))
