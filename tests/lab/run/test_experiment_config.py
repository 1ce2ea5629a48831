"""Experiment files: validation names the file and key path; overrides are validated the same way."""

import subprocess
import sys
from pathlib import Path

import pytest

from icarus_common.errors import ConfigError
from lab.cli import main
from lab.run.experiment import apply_overrides, load_experiment_config

ROOT = Path(__file__).resolve().parents[3]

MINIMAL = """\
name: tiny
env: {id: pharos-accel-v0, config: {zombies: {count: 0}}}
agent:
  algorithm: icarus
  discretizer: {speed: {low: 0, high: 120, bins: 24}}
budget: {timesteps: 200}
"""


def write(tmp_path, text, name="exp.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def error_of(path, overrides=()):
    with pytest.raises(ConfigError) as info:
        load_experiment_config(path, overrides)
    return str(info.value)


def test_minimal_file_fills_defaults_and_round_trips(tmp_path):
    config = load_experiment_config(write(tmp_path, MINIMAL))
    assert config.agent_config.alpha == 0.1 and config.agent_config.epsilon == 0.1
    assert config.budget.timesteps == 200 and config.budget.laps is None
    assert config.output.checkpoint_interval == 2000
    again = load_experiment_config(write(tmp_path, config.to_yaml(), "resolved.yaml"))
    assert again.to_dict() == config.to_dict()


def test_unknown_key_names_path_and_suggests(tmp_path):
    path = write(tmp_path, MINIMAL.replace("algorithm: icarus", "algorithm: icarus\n  alpah: 0.3"))
    message = error_of(path)
    assert message.startswith(f"{path}: agent.alpah is an unknown key; did you mean 'alpha'?")
    top = write(tmp_path, MINIMAL + "sed: 3\n", "top.yaml")
    assert error_of(top).startswith(f"{top}: sed is an unknown key; did you mean 'seed'?")


def test_wrong_type_and_out_of_range(tmp_path):
    path = write(tmp_path, MINIMAL)
    assert error_of(path, ["agent.alpha=3"]) == f"{path}: agent.alpha must be in (0, 1], got 3"
    assert "agent.gamma must be a finite number in [0, 1], got 'fast'" in error_of(path, ["agent.gamma=fast"])
    assert error_of(path, ["budget.timesteps=0"]).startswith(f"{path}: budget.timesteps must be an integer > 0, got 0")
    assert "agent.planning must be one of 'prioritized_sweeping', 'dyna', 'none', got" in error_of(
        path, ["agent.planning=magic"]
    )


def test_budget_needs_exactly_one_kind(tmp_path):
    path = write(tmp_path, MINIMAL)
    assert "give exactly one of budget.timesteps or budget.laps" in error_of(path, ["budget.laps=3"])


def test_unknown_algorithm_and_env_typo_fail_at_load(tmp_path):
    path = write(tmp_path, MINIMAL)
    assert error_of(path, ["agent.algorithm=a2c"]).startswith(
        f"{path}: agent.algorithm: unknown algorithm 'a2c'; allowed: "
    )
    message = error_of(path, ["env.config.speed_limt_ftps=50"])
    assert message == f"{path}: env.config.speed_limt_ftps is an unknown key; did you mean 'speed_limit_ftps'?"
    assert "env.id" in error_of(path, ["env.id=pharos-nothing-v0"])


def test_scientific_notation_and_overrides(tmp_path):
    path = write(tmp_path, MINIMAL.replace("timesteps: 200", "timesteps: 2e3"))
    config = load_experiment_config(path, ["agent.alpha=0.3", "agent.delta=1e-3", "seed=4"])
    assert config.budget.timesteps == 2000
    assert config.agent_config.alpha == 0.3 and config.agent_config.delta == 0.001 and config.seed == 4


def test_override_syntax_errors():
    with pytest.raises(ConfigError, match="--set takes KEY.PATH=VALUE, got 'alpha'"):
        apply_overrides({}, ["alpha"])
    with pytest.raises(ConfigError, match="cannot set seed.x: seed is a int, not a mapping"):
        apply_overrides({"seed": 1}, ["seed.x=2"])


def test_cli_reports_config_errors_in_one_line_with_status_2(tmp_path, capsys):
    path = write(tmp_path, MINIMAL)
    status = main(["train", str(path), "--set", "agent.alpha=-1", "--out", str(tmp_path / "run")])
    captured = capsys.readouterr()
    assert status == 2
    assert captured.err == f"icarus: error: {path}: agent.alpha must be in (0, 1], got -1\n"
    assert not (tmp_path / "run").exists()


def test_console_script_exit_status_and_no_traceback(tmp_path):
    path = write(tmp_path, MINIMAL.replace("icarus", "icarus\n  epsilon: 2"))
    result = subprocess.run(
        [sys.executable, "-m", "lab.cli", "train", str(path)], capture_output=True, text=True, cwd=tmp_path
    )
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert result.stderr.strip() == f"icarus: error: {path}: agent.epsilon must be in [0, 1], got 2"


@pytest.mark.parametrize(
    "name",
    sorted(
        p.name
        for p in (ROOT / "configs").glob("*.yaml")
        if "compare" not in p.name and "reproduce" not in p.name and not p.name.startswith("tune_")  # test_tuning.py
    ),
)
def test_shipped_experiment_files_are_valid(name):
    config = load_experiment_config(ROOT / "configs" / name)
    assert config.name


def test_dqn_refuses_a_lap_budget(tmp_path):
    path = write(
        tmp_path,
        MINIMAL.replace(
            "algorithm: icarus\n  discretizer: {speed: {low: 0, high: 120, bins: 24}}", "algorithm: dqn"
        ).replace("timesteps: 200", "laps: 3"),
    )
    assert error_of(path).startswith(f"{path}: budget.laps: dqn needs budget.timesteps, not budget.laps")


def test_base_files_chain_and_merge_key_by_key(tmp_path):
    write(tmp_path, MINIMAL.replace("budget: {timesteps: 200}", "budget: {timesteps: 200}\nseed: 3"), "base.yaml")
    write(tmp_path, "base: base.yaml\nname: middle\nagent: {alpha: 0.3}\n", "middle.yaml")
    path = write(tmp_path, "base: middle.yaml\nname: top\nagent: {gamma: 0.5}\nenv: {config: {zombies: {count: 1}}}\n")
    config = load_experiment_config(path)
    assert (config.name, config.seed, config.budget.timesteps) == ("top", 3, 200)
    assert (config.agent_config.alpha, config.agent_config.gamma) == (0.3, 0.5)
    assert config.agent_config.discretizer is not None  # kept from the base's agent section
    assert config.env.id == "pharos-accel-v0" and config.env.config == {"zombies": {"count": 1}}


def test_a_whole_number_keyed_mapping_changes_list_items(tmp_path):
    root = ROOT / "configs"
    always = load_experiment_config(root / "multilane_subsumption_always.yaml").to_dict()
    close = load_experiment_config(root / "multilane_subsumption.yaml").to_dict()
    assert always["agent"]["layers"][0]["applicability"] == "always"
    assert close["agent"]["layers"][0]["applicability"] == {"percept": "gap_ahead", "below": 200.0}
    always["agent"]["layers"][0]["applicability"] = close["agent"]["layers"][0]["applicability"]
    assert {**always, "name": close["name"]} == close  # nothing else differs


def test_bad_base_files_are_one_line_errors(tmp_path):
    write(tmp_path, "base: b.yaml\nname: a\n", "a.yaml")
    write(tmp_path, "base: a.yaml\nname: b\n", "b.yaml")
    message = error_of(tmp_path / "a.yaml")
    assert message.startswith(f"{tmp_path / 'a.yaml'}: base: base files form a cycle: ")
    assert (
        error_of(write(tmp_path, "base: nowhere.yaml\nname: c\n", "c.yaml"))
        == f"{tmp_path / 'nowhere.yaml'}: no such file"
    )
    assert (
        error_of(write(tmp_path, "base: 5\nname: d\n", "d.yaml"))
        == f"{tmp_path / 'd.yaml'}: base must name a file, got 5"
    )
    write(tmp_path, MINIMAL, "base.yaml")
    assert error_of(write(tmp_path, "base: base.yaml\nname: e\nagent: {alpha: 7}\n", "e.yaml")) == (
        f"{tmp_path / 'e.yaml'}: agent.alpha must be in (0, 1], got 7"
    )


def test_set_indexes_lists():
    data = {"agent": {"layers": [{"learner": {"alpha": 0.5}}, {"learner": {}}]}}
    changed = apply_overrides(data, ["agent.layers.1.learner.alpha=0.3"])
    assert changed["agent"]["layers"] == [{"learner": {"alpha": 0.5}}, {"learner": {"alpha": 0.3}}]
    assert data["agent"]["layers"][1] == {"learner": {}}  # a copy was changed
    with pytest.raises(ConfigError) as error:
        apply_overrides(data, ["agent.layers.2.learner.alpha=0.3"])
    assert str(error.value) == (
        "--set: agent.layers.2.learner.alpha: cannot set agent.layers.2.learner.alpha: "
        "agent.layers is a list of 2 items; index it with 0..1"
    )


def test_set_through_a_base_file_reaches_a_layer(tmp_path):
    config = load_experiment_config(
        ROOT / "configs" / "multilane_subsumption_always.yaml", ["agent.layers.1.learner.alpha=0.25"], check_env=False
    )
    assert config.agent_config.layers[1].learner.alpha == 0.25
    assert config.agent_config.layers[0].learner.alpha == 0.5
