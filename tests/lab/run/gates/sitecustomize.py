"""Test hooks, on PYTHONPATH only in the tests that kill a process at a known point whatever the
machine's load (tests/lab/run/test_sweep_resume.py, test_training_run.py); nothing here without them.

* ICARUS_TEST_SWEEP_GATE=DIR: every run of seed 1 or more stops at step 200 of its training, touches
  DIR/blocked-<pid> and waits there until a signal ends its process; seed 0 runs train normally. So a
  sweep is interrupted with some runs finished, some half-way and some not started.
* ICARUS_TEST_TRAIN_GATE=DIR: right after writing its second checkpoint a training touches
  DIR/blocked-<pid> and waits there until a signal ends it. So a run is killed with two checkpoints
  and never after it has finished.
"""

import os

_SWEEP_GATE = os.environ.get("ICARUS_TEST_SWEEP_GATE")
_TRAIN_GATE = os.environ.get("ICARUS_TEST_TRAIN_GATE")


def _wait_forever(gate: str) -> None:
    import time
    from pathlib import Path

    (Path(gate) / f"blocked-{os.getpid()}").touch()
    while True:
        time.sleep(1)


if _SWEEP_GATE:
    from stable_baselines3.common.callbacks import BaseCallback

    import lab.run.training as _training

    class _Block(BaseCallback):
        def _on_step(self) -> bool:
            if self.model.num_timesteps == 200:
                _wait_forever(_SWEEP_GATE)
            return True

    _real_train = _training.train

    def _train(config, run_dir=None, **kwargs):
        if config.seed >= 1:
            kwargs["extra_callbacks"] = [*(kwargs.get("extra_callbacks") or []), _Block()]
        return _real_train(config, run_dir, **kwargs)

    _training.train = _train

if _TRAIN_GATE:
    from lab.run.callbacks import CheckpointCallback

    _real_on_step = CheckpointCallback._on_step

    def _on_step(self) -> bool:
        result = _real_on_step(self)
        if len(list(self.run.checkpoints.glob("model_*_steps*"))) >= 2:
            _wait_forever(_TRAIN_GATE)
        return result

    CheckpointCallback._on_step = _on_step
