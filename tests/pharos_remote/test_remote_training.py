"""`icarus train` against a remote Pharos/R, by changing only the env section of a config."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_remote_support import ServerProcess

from lab.cli import main
from lab.run.trajectory_log import read_trajectory

LOCAL_ENV = "env: {id: pharos-accel-v0, config: {}}"
CONFIG = """\
name: remote
{env}
agent:
  algorithm: icarus
  alpha: 0.5
  discretizer: {{speed: {{low: -1.25, high: 121.25, bins: 49}}}}
budget: {{timesteps: 400}}
seed: 5
evaluation: {{interval: 200, episodes: 1}}
output: {{checkpoint_interval: 200, plot: true}}
"""


@pytest.fixture(scope="module")
def accel_server(tmp_path_factory):
    server = ServerProcess("pharos-accel-v0", log_path=tmp_path_factory.mktemp("server") / "server.log")
    yield server
    server.kill()


def test_train_remote_gives_the_local_run_and_a_complete_run_folder(tmp_path, accel_server):
    local_cfg, remote_cfg = tmp_path / "local.yaml", tmp_path / "remote.yaml"
    local_cfg.write_text(CONFIG.format(env=LOCAL_ENV))
    remote_env = (
        f"env: {{id: pharos-remote-v0, kwargs: {{address: '{accel_server.address}', env_id: pharos-accel-v0}}}}"
    )
    remote_cfg.write_text(CONFIG.format(env=remote_env))
    assert main(["train", str(local_cfg), "--out", str(tmp_path / "local"), "--no-progress"]) == 0
    assert main(["train", str(remote_cfg), "--out", str(tmp_path / "remote"), "--no-progress"]) == 0
    local, remote = read_trajectory(tmp_path / "local"), read_trajectory(tmp_path / "remote")
    for column in ("speed_ftps", "position_ft", "action", "reward", "cumulative_distance_ft"):
        np.testing.assert_array_equal(local[column], remote[column])
    for name in ("monitor.csv", "evaluations.npz", "model.npz", "speed_vs_distance.png"):
        assert (tmp_path / "remote" / name).exists()
    assert main(["evaluate", str(tmp_path / "remote"), "--episodes", "1"]) == 0


@pytest.fixture(scope="module")
def multilane_server(tmp_path_factory):
    server = ServerProcess("pharos-multilane-v0", log_path=tmp_path_factory.mktemp("server") / "server.log")
    yield server
    server.kill()


def test_subsumption_stack_trains_against_a_remote_multilane_env_like_a_local_one(tmp_path, multilane_server):
    from lab.run.yaml_io import dump_yaml, load_yaml_file

    base = load_yaml_file(Path(__file__).resolve().parents[2] / "configs/multilane_subsumption.yaml")
    base.update(
        budget={"timesteps": 300}, seed=2, evaluation={"interval": 0}, output={"checkpoint_interval": 0, "plot": False}
    )
    local_cfg, remote_cfg = tmp_path / "local.yaml", tmp_path / "remote.yaml"
    local_cfg.write_text(dump_yaml(base))
    base["env"] = {
        "id": "pharos-remote-v0",
        "kwargs": {"address": multilane_server.address, "env_id": "pharos-multilane-v0"},
    }
    remote_cfg.write_text(dump_yaml(base))
    assert main(["train", str(local_cfg), "--out", str(tmp_path / "local"), "--no-progress"]) == 0
    assert main(["train", str(remote_cfg), "--out", str(tmp_path / "remote"), "--no-progress"]) == 0
    local, remote = read_trajectory(tmp_path / "local"), read_trajectory(tmp_path / "remote")
    for column in ("speed_ftps", "lane", "action", "reward"):
        np.testing.assert_array_equal(local[column], remote[column])
    assert len(set(local["action"].tolist())) > 3  # the stack really drove, several joint commands


def test_unreachable_server_is_a_one_line_config_error(tmp_path, capsys):
    path = tmp_path / "remote.yaml"
    path.write_text(CONFIG.format(env="env: {id: pharos-remote-v0, kwargs: {address: '127.0.0.1:9', timeout: 2}}"))
    assert main(["train", str(path), "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"icarus: error: {path}: env: ") and err.count("\n") == 1
