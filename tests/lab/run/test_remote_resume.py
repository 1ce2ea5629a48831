"""Remote training whose server stops: `train` ends with one line saying how to resume, and the resume
may point the run at a new server address (where the env is served is not a learning setting)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from stable_baselines3.common.callbacks import BaseCallback

TESTS = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(TESTS / "pharos_remote"))
from test_remote_support import ServerProcess  # noqa: E402

from icarus_common.errors import UserError  # noqa: E402
from lab.cli import main  # noqa: E402
from lab.run.experiment import load_experiment_config  # noqa: E402
from lab.run.training import train  # noqa: E402
from lab.run.trajectory_log import read_trajectory  # noqa: E402

CONFIG = """\
name: remote
env: {{id: pharos-remote-v0, kwargs: {{address: '{address}', env_id: pharos-accel-v0}}}}
agent: {{algorithm: icarus, alpha: 0.5, discretizer: {{speed: [0, 20, 40, 60, 80, 121]}}}}
budget: {{timesteps: 800}}
seed: 5
evaluation: {{interval: 0, episodes: 1}}
output: {{checkpoint_interval: 200, plot: false}}
"""


class _StopServer(BaseCallback):
    """Stops the server right after the checkpoint of step 400 (extra callbacks run last)."""

    def __init__(self, server: ServerProcess) -> None:
        super().__init__()
        self.server = server

    def _on_step(self) -> bool:
        if self.model.num_timesteps == 400:
            self.server.kill()
        return True


def test_a_stopped_server_is_one_line_and_the_resume_takes_a_new_address(tmp_path, capsys):
    first = ServerProcess("pharos-accel-v0", log_path=tmp_path / "first.log")
    second = None
    try:
        path, run = tmp_path / "remote.yaml", tmp_path / "run"
        path.write_text(CONFIG.format(address=first.address))
        with pytest.raises(UserError) as caught:
            train(load_experiment_config(path), run, progress=False, extra_callbacks=[_StopServer(first)])
        message = str(caught.value)
        assert message.startswith("the env connection was lost (") and "\n" not in message
        assert message.endswith(
            f"the run is kept up to its last checkpoint: continue it with 'icarus train --resume {run}' "
            "(with --set env.kwargs.address=HOST:PORT if the server moved)"
        )
        second = ServerProcess("pharos-accel-v0", log_path=tmp_path / "second.log")
        assert second.address != first.address
        # the other keys of the run stay refused
        assert main(["train", "--resume", str(run), "--set", "env.kwargs.env_id=pharos-accel-v1"]) == 2
        assert "--set env.kwargs.env_id refused" in capsys.readouterr().err
        assert (
            main(["train", "--resume", str(run), "--set", f"env.kwargs.address={second.address}", "--no-progress"]) == 0
        )
        assert read_trajectory(run)["step"].tolist() == list(range(1, 801))
        assert load_experiment_config(run / "config.yaml").env.kwargs["address"] == second.address
        # the address is recorded: a later resume (or extension) goes to the new server without --set
        assert main(["train", "--resume", str(run), "--set", "budget.timesteps=1000", "--no-progress"]) == 0
        assert read_trajectory(run)["step"][-1] == 1000
    finally:
        first.kill()
        if second is not None:
            second.kill()
