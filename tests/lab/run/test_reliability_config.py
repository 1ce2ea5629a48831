"""Issue 17 on config values: NaN and +-inf in every numeric key of every config model, YAML alias
bombs and huge integers in every YAML reader, and the mistakes only the agent can see (a
discretiser percept the env lacks, a Q-table too large): each a one-line error naming the key,
exit 2 in the CLI, before any run folder is made."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest

from baselines.dqn_config import DqnConfig
from baselines.rule_based_config import RuleBasedConfig
from envs.env_config import AccelConfig, MultilaneConfig
from icarus.config import IcarusConfig
from icarus_common.errors import ConfigError, short_repr, validate_model
from lab.cli import main
from lab.run.experiment import validate_experiment
from lab.run.yaml_io import MAX_ALIAS_EXPANSION, load_yaml_file, load_yaml_text
from subsumption.stack_config import StackConfig

ROOT = Path(__file__).resolve().parents[3]
EXPERIMENT = load_yaml_file(ROOT / "configs" / "accel.yaml")
STACK = {k: v for k, v in load_yaml_file(ROOT / "configs" / "multilane_subsumption.yaml")["agent"].items()}
STACK.pop("algorithm")
DQN = {k: v for k, v in load_yaml_file(ROOT / "configs" / "dqn_accel.yaml")["agent"].items() if k != "algorithm"}


def _experiment(data):
    return validate_experiment(data, source="x.yaml", check_env=False)


#: model name -> (validate(data), a valid input: the shipped configs, so the lists of bins are there)
MODELS = {
    "AccelConfig": (lambda d: validate_model(AccelConfig, d), {}),
    "MultilaneConfig": (lambda d: validate_model(MultilaneConfig, d), {}),
    "IcarusConfig": (lambda d: validate_model(IcarusConfig, d), {k: v for k, v in EXPERIMENT["agent"].items()
                                                                  if k != "algorithm"}),
    "DqnConfig": (lambda d: validate_model(DqnConfig, d), DQN),
    "RuleBasedConfig": (lambda d: validate_model(RuleBasedConfig, d), {}),
    "StackConfig": (lambda d: validate_model(StackConfig, d), STACK),
    "ExperimentConfig": (_experiment, EXPERIMENT),
}  # fmt: skip


def _full(name):
    """The model's input with every default written out (so every key is fed a bad value)."""
    validate, base = MODELS[name]
    validated = validate(copy.deepcopy(base))
    return validated.to_dict() if name == "ExperimentConfig" else validated.model_dump(mode="python")


def _numeric_leaves(value, path=()):
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _numeric_leaves(item, (*path, key))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            yield from _numeric_leaves(item, (*path, index))
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        yield path


CASES = [(name, path) for name in MODELS for path in _numeric_leaves(_full(name))]
NON_FINITE = [math.nan, math.inf, -math.inf]
#: the counts the issue's closing note reports
CONFIG_VALUE_CASES = len(CASES) * len(NON_FINITE)


def test_the_walk_reaches_every_model_and_the_nested_keys():
    names = {name for name, _ in CASES}
    assert names == set(MODELS)
    paths = {".".join(map(str, path)) for name, path in CASES}
    for expected in ("zombies.spacing_ft", "progress_reward", "max_lap_time_s", "discretizer.speed.low",
                     "layers.0.learner.alpha", "learning_rate", "time_headway_s", "agent.alpha"):  # fmt: skip
        assert expected in paths
    assert len(CASES) > 150


@pytest.mark.parametrize("value", NON_FINITE, ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize(("model", "path"), CASES, ids=[f"{n}:{'.'.join(map(str, p))}" for n, p in CASES])
def test_every_numeric_key_refuses_nan_and_infinity(model, path, value):
    validate, _ = MODELS[model]
    data = _full(model)
    node = data
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value
    with pytest.raises(ValueError) as caught:  # ConfigError (env models: their own ValueError)
        validate(data)
    message = str(caught.value).splitlines()[0]
    assert str(path[0]) in message or str(path[-1]) in message, message


# --------------------------------------------------------------------------- YAML readers


def bomb(levels: int, width: int = 9) -> str:
    lines = [f"&l0 [{', '.join(['lol'] * width)}]"]
    for level in range(1, levels):
        lines.append(f"&l{level} [{', '.join([f'*l{level - 1}'] * width)}]")
    return "[" + ", ".join(lines) + "]"


@pytest.mark.parametrize("levels", [5, 9])
def test_alias_bombs_are_refused_before_they_are_built(levels):
    with pytest.raises(ConfigError) as caught:
        load_yaml_text(f"seed: {bomb(levels)}\n", source="bomb.yaml")
    message = str(caught.value)
    assert message.startswith("bomb.yaml: its aliases expand to ")
    assert f"at most {MAX_ALIAS_EXPANSION} more are allowed (a YAML alias bomb?)" in message
    assert len(message) < 300


def test_ordinary_aliases_and_merge_keys_still_work():
    data = load_yaml_text("a: &x {k: 1, l: [1, 2]}\nb: *x\nc: {<<: *x, j: 2}\n")
    assert data == {"a": {"k": 1, "l": [1, 2]}, "b": {"k": 1, "l": [1, 2]}, "c": {"k": 1, "l": [1, 2], "j": 2}}
    shipped = load_yaml_file(ROOT / "configs" / "multilane_subsumption.yaml")  # uses &learner / *learner
    assert shipped["agent"]["layers"][0]["learner"] == shipped["agent"]["layers"][1]["learner"]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("a: &a [*a]\n", "x.yaml: a recursive alias (line 1, column 4): a value may not contain itself"),
        ("a: &a {b: *a}\n", "x.yaml: a recursive alias (line 1, column 4): a value may not contain itself"),
        ("a: " + "9" * 5000 + "\n", "x.yaml: not valid YAML: an integer of more than 4300 digits (no config value "
         "needs one)"),
        ("a: 0x" + "f" * 5000 + "\n", "x.yaml: not valid YAML: an integer of more than 4300 digits (no config value "
         "needs one)"),
        ("a: " + "[" * 3000 + "]" * 3000 + "\n", "x.yaml: not valid YAML: nested too deeply"),
    ],
)  # fmt: skip
def test_recursive_aliases_huge_integers_and_deep_nesting(text, message):
    with pytest.raises(ConfigError) as caught:
        load_yaml_text(text, source="x.yaml")
    assert str(caught.value) == message


def test_quoted_input_is_cut_to_a_bounded_length():
    assert short_repr("x" * 10_000) == "'" + "x" * 196 + "..."
    assert short_repr(1 << 20000) == "<an integer of 20001 bits>"
    with pytest.raises(ConfigError) as caught:
        validate_model(IcarusConfig, {"alpha": ["y" * 100_000]})
    assert len(str(caught.value)) < 400


# --------------------------------------------------------------------------- through the CLI


def run_cli(capsys, tmp_path, *arguments):
    code = main(["train", str(ROOT / "configs" / "accel.yaml"), "--set", f"output.folder={tmp_path}/run",
                 "--set", "budget.laps=1", *arguments])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("icarus: error: "), err
    assert "Traceback" not in err and len(err) < 500
    assert not (tmp_path / "run").exists(), "a run folder was made"
    return err.strip()


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("agent.discretizer.speeed=[0, 1]", "configs/accel.yaml: agent.discretizer: discretizer names unknown "
         "percept 'speeed'; the environment's percepts are: speed, gap_ahead"),
        ("agent.discretizer={speed: {low: 0, high: 1, bins: 100000}, gap_ahead: {low: 0, high: 1, bins: 100000}}",
         "configs/accel.yaml: agent.discretizer: a Q-table of 10000000000 states x 7 actions has more than "
         "50,000,000 entries; use fewer discretiser bins"),
        ("seed=" + "1" * 5000, "--set: not valid YAML: an integer of more than 4300 digits (no config value needs "
         "one)"),
        ("env.config.progress_reward=.nan", "configs/accel.yaml: env.config.progress_reward must be a finite number "
         "in [0, 1000000], got nan"),
        ("env.config.progress_reward=-.inf", "configs/accel.yaml: env.config.progress_reward must be a finite number "
         "in [0, 1000000], got -inf"),
        ("env.config.zombies.spacing_ft=.nan", "configs/accel.yaml: env.config.zombies.spacing_ft must be a finite "
         "number in [20, 1000000], got nan"),
        ("env.config.max_lap_time_s=.nan", "configs/accel.yaml: env.config.max_lap_time_s must be a finite number "
         "in (0, 3600], got nan"),
        ("agent.alpha=.nan", "configs/accel.yaml: agent.alpha must be a finite number in (0, 1], got nan"),
        # a control character in --set was a yaml.reader.ReaderError traceback
        ("agent.alpha=1\x00", "--set: not valid YAML (character 2): the control character #x0000 is not allowed "
         "in a config"),
    ],
)  # fmt: skip
def test_cli_mistakes_are_one_line_before_any_run_folder(capsys, tmp_path, override, message):
    err = run_cli(capsys, tmp_path, "--set", override)
    assert err == f"icarus: error: {message}".replace("configs/accel.yaml", str(ROOT / "configs" / "accel.yaml"))


@pytest.mark.parametrize("levels", [5, 9])
def test_an_alias_bomb_in_a_config_file_is_one_short_line(capsys, tmp_path, levels):
    path = tmp_path / "bomb.yaml"
    path.write_text(f"base: {ROOT / 'configs' / 'accel.yaml'}\nseed: {bomb(levels)}\n")
    code = main(["train", str(path), "--set", f"output.folder={tmp_path}/run"])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith(f"icarus: error: {path}: its aliases expand to ") and len(err) < 300
    assert not (tmp_path / "run").exists()
    code = main(["train", str(ROOT / "configs" / "accel.yaml"), "--set", f"seed={bomb(levels)}"])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("icarus: error: --set: its aliases expand to ") and len(err) < 300


def test_alias_bombs_in_comparison_and_reproduction_files(tmp_path):
    from lab.experiments.comparison import load_compare_config
    from lab.experiments.reproduction import load_reproduce_config

    path = tmp_path / "bomb.yaml"
    path.write_text(f"runs: {bomb(9)}\n")
    for reader in (load_compare_config, load_reproduce_config):
        with pytest.raises(ConfigError, match="its aliases expand to"):
            reader(path)


@pytest.mark.parametrize(("character", "shown"), [("\x01", "#x0001"), ("\x00", "#x0000"), ("\x1b", "#x001b")])
def test_a_control_character_in_a_config_file_is_one_line(capsys, tmp_path, character, shown):
    # the YAML loader was built before the try: yaml.reader.ReaderError and a traceback
    path = tmp_path / "ctl.yaml"
    path.write_text(f"name: a{character}b\n")
    assert main(["train", str(path), "--out", str(tmp_path / "run")]) == 2
    assert capsys.readouterr().err == (
        f"icarus: error: {path}: not valid YAML (character 8): the control character {shown} is not allowed "
        "in a config\n"
    )


def test_a_config_file_is_read_up_to_a_bound(capsys, tmp_path):
    # icarus train /dev/zero read until the memory ran out
    assert main(["train", "/dev/zero", "--out", str(tmp_path / "run")]) == 2
    assert capsys.readouterr().err == "icarus: error: /dev/zero: is larger than 1 MiB; a config file is a few KB\n"
    big = tmp_path / "big.yaml"
    big.write_text("name: x\n" + "# padding\n" * 110_000)
    assert main(["train", str(big), "--out", str(tmp_path / "run")]) == 2
    assert capsys.readouterr().err == f"icarus: error: {big}: is larger than 1 MiB; a config file is a few KB\n"
    assert not (tmp_path / "run").exists()
