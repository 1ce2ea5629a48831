"""Test hook (on PYTHONPATH only in tests/lab/run/test_sweep_resume.py): with ICARUS_TEST_SWEEP_GATE=DIR,
every run of seed 1 or more stops at step 200 of its training, touches DIR/blocked-<pid> and waits
there until a signal ends its process; seed 0 runs train normally. So a sweep is interrupted at a
known point (some runs finished, some half-way, some not started) whatever the machine's load."""

import os

_GATE = os.environ.get("ICARUS_TEST_SWEEP_GATE")

if _GATE:
    import time
    from pathlib import Path

    from stable_baselines3.common.callbacks import BaseCallback

    import lab.run.training as _training

    class _Block(BaseCallback):
        def _on_step(self) -> bool:
            if self.model.num_timesteps == 200:
                (Path(_GATE) / f"blocked-{os.getpid()}").touch()
                while True:
                    time.sleep(1)
            return True

    _real_train = _training.train

    def _train(config, run_dir=None, **kwargs):
        if config.seed >= 1:
            kwargs["extra_callbacks"] = [*(kwargs.get("extra_callbacks") or []), _Block()]
        return _real_train(config, run_dir, **kwargs)

    _training.train = _train
