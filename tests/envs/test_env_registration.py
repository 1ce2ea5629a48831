"""import envs registers the three ids, idempotently, without importing highway-env or pharos_remote."""

import importlib
import subprocess
import sys
import warnings

import gymnasium as gym

import envs


def test_ids_registered_with_string_entry_points():
    assert gym.spec("pharos-accel-v0").entry_point == "envs.acceleration_task:PharosAccelEnv"
    assert gym.spec("pharos-multilane-v0").entry_point == "envs.multilane_task:PharosMultilaneEnv"
    assert gym.spec("pharos-remote-v0").entry_point == "pharos_remote.client:RemoteEnv"
    assert gym.spec("pharos-accel-v1").entry_point == "envs.acceleration_task:PharosAccelV1Env"
    assert gym.spec("pharos-multilane-v1").entry_point == "envs.multilane_task:PharosMultilaneV1Env"


def test_reimport_and_reload_are_silent():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        importlib.import_module("envs")
        importlib.reload(envs)
    assert gym.spec("pharos-accel-v0").entry_point == "envs.acceleration_task:PharosAccelEnv"


def test_module_prefixed_make_and_lazy_imports():
    env = gym.make("envs:pharos-accel-v0")
    assert type(env.unwrapped).__name__ == "PharosAccelEnv"
    code = (
        "import sys, envs; "
        "assert 'pharos_remote' not in sys.modules and 'highway_env' not in sys.modules, sorted(sys.modules); "
        "print(envs.LANE_CHANGES)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "('keep', 'left', 'right')"
