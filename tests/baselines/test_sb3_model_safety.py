"""SB3 model zips load without unpickling: a crafted ``":serialized:"`` entry never runs.

SB3's own ``load`` passes every ``":serialized:"`` entry of the zip's ``data`` to cloudpickle; the
project's loader supplies each of them from the experiment's config instead (baselines/sb3_zip.py).
The malicious payload here is a pickle that calls ``os.system("touch <marker>")`` when unpickled.
"""

from __future__ import annotations

import base64
import json
import os
import pickle
import zipfile
from pathlib import Path

import numpy as np
import pytest

from baselines import dqn, ppo, sb3_zip
from icarus_common.errors import UserError
from lab.cli import main
from lab.run.experiment import load_experiment_config

ROOT = Path(__file__).resolve().parents[2]
MODULES = {"dqn": (dqn, sb3_zip.SERIALIZED_DQN), "ppo": (ppo, sb3_zip.SERIALIZED_PPO)}


class _Touch:
    """Unpickling this runs ``os.system(command)``."""

    def __init__(self, command: str) -> None:
        self.command = command

    def __reduce__(self):
        return os.system, (self.command,)


def _payload(marker: Path) -> str:
    return base64.b64encode(pickle.dumps(_Touch(f"touch {marker}"))).decode()


def _rewrite_data(source: Path, target: Path, change) -> None:
    with zipfile.ZipFile(source) as old, zipfile.ZipFile(target, "w") as new:
        for info in old.infolist():
            content = old.read(info)
            if info.filename == "data":
                data = json.loads(content)
                change(data)
                content = json.dumps(data).encode()
            new.writestr(info, content)


@pytest.fixture(scope="module", params=sorted(MODULES))
def saved(request, tmp_path_factory):
    """(algorithm, experiment file, config, env, path of a freshly built and saved model)."""
    name = request.param
    experiment = ROOT / "configs" / f"{name}_accel.yaml"
    config = load_experiment_config(experiment)
    env = config.make_env()
    path = tmp_path_factory.mktemp(name) / "model.zip"
    MODULES[name][0].build(config.agent_config, env, 3).save(path)
    return name, experiment, config, env, path


def test_the_pickled_entries_are_the_ones_this_code_saves(saved):
    name, _, _, _, path = saved
    data = sb3_zip.read_data(path)
    pickled = {key for key, item in data.items() if isinstance(item, dict) and ":serialized:" in item}
    assert pickled == MODULES[name][1]


def test_a_malicious_payload_in_every_pickled_entry_never_runs(saved, tmp_path):
    """Each entry's pickle replaced by one that touches a file: the loader never reads it, so the
    model loads and acts exactly as the original."""
    name, _, config, env, path = saved
    module, entries = MODULES[name]
    marker = tmp_path / "PWNED"
    crafted = tmp_path / "crafted.zip"

    def poison(data: dict) -> None:
        for key in entries:
            data[key][":serialized:"] = _payload(marker)

    _rewrite_data(path, crafted, poison)
    original = module.load(path, env, config.agent_config)
    loaded = module.load(crafted, env, config.agent_config)
    assert not marker.exists()
    observations = np.array([[0.0, 500.0], [60.0, 100.0], [120.0, 0.0]], dtype=np.float32)
    assert loaded.predict(observations, deterministic=True)[0].tolist() == (
        original.predict(observations, deterministic=True)[0].tolist()
    )


def test_an_extra_pickled_entry_is_refused_by_evaluate_in_one_line(saved, tmp_path, capsys):
    name, experiment, _, _, path = saved
    marker = tmp_path / "PWNED"
    crafted = tmp_path / "crafted.zip"
    algorithm = name.upper()

    def add(data: dict) -> None:
        data["verbose"] = {":type:": "<class 'int'>", ":serialized:": _payload(marker)}

    _rewrite_data(path, crafted, add)
    assert main(["evaluate", str(crafted), "--config", str(experiment), "--out", str(tmp_path / "out.json")]) == 2
    assert not marker.exists()
    assert capsys.readouterr().err == (
        f"icarus: error: {crafted}: cannot load as a {algorithm} model: entry 'verbose' holds a pickled Python "
        f"object that no {algorithm} model of this code saves; pickles can run code, so the file is not loaded "
        "(docs/security.md)\n"
    )


def test_a_model_of_another_architecture_is_refused(saved, tmp_path):
    name, _, config, env, path = saved
    module = MODULES[name][0]
    other = config.agent_config.model_copy(update={"policy_kwargs": type(config.agent_config.policy_kwargs)(
        net_arch=[8])})  # fmt: skip
    with pytest.raises(UserError) as caught:
        module.load(path, env, other)
    message = str(caught.value)
    assert message == (
        f"{path}: cannot load as a {name.upper()} model: its 'policy_kwargs' has net_arch=[256, 256], the "
        "experiment's has net_arch=[8]; is the experiment file the one this model was trained with?"
    )


def test_a_missing_pickled_entry_is_refused(saved, tmp_path):
    name, _, config, env, path = saved
    crafted = tmp_path / "crafted.zip"
    _rewrite_data(path, crafted, lambda data: data.pop("lr_schedule"))
    with pytest.raises(UserError) as caught:
        MODULES[name][0].load(crafted, env, config.agent_config)
    assert str(caught.value) == (
        f"{crafted}: cannot load as a {name.upper()} model: not a {name.upper()} model of this code: its data lacks "
        "the entries lr_schedule"
    )


def test_a_model_for_other_spaces_is_refused(saved, tmp_path):
    import gymnasium as gym

    name, _, config, _, path = saved
    other = gym.make("pharos-multilane-v0")
    with pytest.raises(UserError) as caught:
        MODULES[name][0].load(path, other, config.agent_config)
    assert str(caught.value).startswith(f"{path}: cannot load as a {name.upper()} model: its 'observation_space' has ")


def test_without_env_or_config_the_zip_descriptions_rebuild_the_same_model(saved):
    name, _, config, env, path = saved
    module = MODULES[name][0]
    alone = module.load(path)
    assert alone.observation_space == env.observation_space and alone.action_space == env.action_space
    observations = np.array([[0.0, 500.0], [60.0, 100.0], [120.0, 0.0]], dtype=np.float32)
    assert alone.predict(observations, deterministic=True)[0].tolist() == (
        module.load(path, env, config.agent_config).predict(observations, deterministic=True)[0].tolist()
    )


def test_train_resume_from_a_crafted_checkpoint_never_runs_it(tmp_path, capsys):
    """``train --resume`` loads the newest checkpoint: a crafted one is refused before SB3 sees it."""
    import yaml

    experiment = tmp_path / "dqn.yaml"
    experiment.write_text(yaml.safe_dump({
        "name": "dqn_t", "env": {"id": "pharos-accel-v0"},
        "agent": {"algorithm": "dqn", "learning_starts": 50, "buffer_size": 500, "policy_kwargs": {"net_arch": [8]}},
        "budget": {"timesteps": 200}, "seed": 5, "evaluation": {"interval": 0, "episodes": 1},
        "output": {"checkpoint_interval": 100, "plot": False},
    }))  # fmt: skip
    run = tmp_path / "run"
    assert main(["train", str(experiment), "--out", str(run), "--no-progress"]) == 0
    (run / "checkpoints" / "model_200_steps.zip").unlink()
    (run / "model.zip").unlink()
    checkpoint = run / "checkpoints" / "model_100_steps.zip"
    marker = tmp_path / "PWNED"

    def craft(data: dict) -> None:
        for key in sb3_zip.SERIALIZED_DQN:
            data[key][":serialized:"] = _payload(marker)
        data["gamma"] = {":type:": "<class 'float'>", ":serialized:": _payload(marker)}

    crafted = tmp_path / "crafted.zip"
    _rewrite_data(checkpoint, crafted, craft)
    crafted.replace(checkpoint)
    capsys.readouterr()
    assert main(["train", "--resume", str(run), "--no-progress"]) == 2
    assert not marker.exists()
    assert capsys.readouterr().err == (
        f"icarus: error: {checkpoint}: cannot load as a DQN model: entry 'gamma' holds a pickled Python object that "
        "no DQN model of this code saves; pickles can run code, so the file is not loaded (docs/security.md)\n"
    )


def test_a_plain_entry_that_would_replace_a_method_is_refused(saved, tmp_path):
    name, _, config, env, path = saved
    crafted = tmp_path / "crafted.zip"
    _rewrite_data(path, crafted, lambda data: data.update(predict=1))
    with pytest.raises(UserError) as caught:
        MODULES[name][0].load(crafted, env, config.agent_config)
    assert str(caught.value) == (
        f"{crafted}: cannot load as a {name.upper()} model: its data entry 'predict' would replace the "
        f"{name.upper()} attribute of that name"
    )
