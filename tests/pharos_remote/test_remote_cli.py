"""``icarus serve-env``: arguments, user errors, and clean shutdown on SIGTERM/SIGINT."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_remote_support import ROOT, ServerProcess

from icarus_common.errors import UserError
from lab.commands import serve_env
from pharos_remote import RemoteConnectionError, RemoteEnv


def run_cli(*args: str, timeout: float = 60):
    return subprocess.run(
        [sys.executable, "-m", "lab.cli", "serve-env", *args],
        cwd=ROOT, capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL,
    )  # fmt: skip


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_signal_shuts_down_cleanly_and_frees_the_port(tmp_path, sig):
    server = ServerProcess("CartPole-v1", log_path=tmp_path / "server.log")
    try:
        assert server.host == "127.0.0.1"
        busy = RemoteEnv(server.address)  # a client in the middle of an episode
        busy.reset(seed=0)
        busy.step(0)
        idle = RemoteEnv(server.address)  # one that never reset
        assert server.stop(sig) == 0
        log = server.log()
        assert "shutting down: closing 2 connection(s)" in log
        assert f"stopped by {sig.name}" in log
        with pytest.raises(RemoteConnectionError) as caught:
            busy.step(1)
        assert str(caught.value) == f"{server.address}: server shutting down"
        with pytest.raises(RemoteConnectionError, match="server shutting down"):
            idle.reset()
        # nothing listens any more, and a new server can bind the same port at once
        with pytest.raises(ConnectionRefusedError):
            socket.create_connection((server.host, server.port), timeout=5).close()
        again = ServerProcess("CartPole-v1", log_path=tmp_path / "again.log", port=server.port)
        try:
            assert again.port == server.port
            env = RemoteEnv(again.address)
            env.reset(seed=0)
            env.close()
            assert again.stop() == 0
        finally:
            again.kill()
    finally:
        server.kill()


def test_default_bind_is_loopback_and_the_ready_line_names_the_env(tmp_path):
    server = ServerProcess("FrozenLake-v1", "--env-config", "{}", log_path=tmp_path / "server.log")
    try:
        assert server.line == f"serving FrozenLake-v1 on 127.0.0.1:{server.port} (protocol 1, pid {server.proc.pid})"
        assert "no token" in server.log()
    finally:
        server.kill()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["Nope-v0", "--port", "0"], "icarus: error: cannot make 'Nope-v0': Environment `Nope` doesn't exist. Did you mean: `Hopper`?"),
        (["CartPole-v1", "--env-config", "{oops"],
         "icarus: error: --env-config: not valid JSON: Expecting property name enclosed in double quotes "
         "(line 1 column 2)"),
        (["CartPole-v1", "--env-config", "[1]"], "icarus: error: --env-config: must be a JSON object, got list"),
        (["CartPole-v1", "--env-config", '{"x": 1}', "--port", "0"],
         "icarus: error: cannot serve 'CartPole-v1': TypeError: CartPoleEnv.__init__() got an unexpected keyword "
         "argument 'config' was raised from the environment creator for CartPole-v1 with kwargs ({'config': {'x': 1}})"),
        (["CartPole-v1", "--token-file", "/nonexistent/token"],
         "icarus: error: --token-file: /nonexistent/token: no such file"),
        (["CartPole-v1", "--port", "70000"], "icarus: error: --port: 70000 is not in 0..65535"),
        (["CartPole-v1", "--max-connections", "0"], "icarus: error: --max-connections: must be at least 1, got 0"),
        (["missing.yaml"], "icarus: error: missing.yaml: no such config file"),
    ],
)  # fmt: skip
def test_user_errors_print_one_line_and_exit_2(args, message):
    result = run_cli(*args)
    assert result.returncode == 2, result.stderr
    assert result.stdout == ""
    assert result.stderr.strip().splitlines()[-1] == message


def test_empty_token_file_is_a_user_error(tmp_path):
    (tmp_path / "token").write_text("\n")
    result = run_cli("CartPole-v1", "--token-file", str(tmp_path / "token"))
    assert result.returncode == 2
    assert (
        result.stderr.strip().splitlines()[-1]
        == f"icarus: error: --token-file: {tmp_path / 'token'}: the file is empty"
    )


def test_a_port_in_use_is_a_user_error():
    with socket.create_server(("127.0.0.1", 0)) as holder:
        port = holder.getsockname()[1]
        result = run_cli("CartPole-v1", "--port", str(port))
    assert result.returncode == 2
    assert (
        result.stderr.strip().splitlines()[-1]
        == f"icarus: error: cannot listen on 127.0.0.1:{port}: Address already in use"
    )


def test_fixed_config_refuses_client_configs(tmp_path):
    from pharos_remote import RemoteEnvCreationError

    server = ServerProcess("test_remote_support:Toy-v0", "--fixed-config", log_path=tmp_path / "server.log")
    try:
        with pytest.raises(RemoteEnvCreationError) as caught:
            RemoteEnv(server.address, config={"horizon": 2})
        assert str(caught.value) == (
            f"{server.address}: this server does not accept a client config (it runs a fixed config)"
        )
        env = RemoteEnv(server.address)
        env.reset(seed=0)
        env.close()
    finally:
        server.kill()


def test_env_config_reaches_the_served_env(tmp_path):
    server = ServerProcess("test_remote_support:Toy-v0", "--env-config", '{"horizon": 2}', log_path=tmp_path / "s.log")
    try:
        env = RemoteEnv(server.address)
        env.reset(seed=0)
        assert [env.step(env.action_space.sample())[3] for _ in range(2)] == [False, True]
        env.close()
    finally:
        server.kill()


# --------------------------------------------------------------------------- CONFIG_OR_ENV_ID resolution


def test_an_env_id_resolves_to_itself_with_the_env_config():
    assert serve_env.resolve_target("pharos-accel-v0", {"a": 1}) == ("pharos-accel-v0", {"a": 1})


def test_a_yaml_config_serves_its_env_section(tmp_path, monkeypatch):
    import lab.run.experiment as experiment_config

    path = tmp_path / "exp.yaml"
    path.write_text("name: x\n")
    seen = []

    def fake_load(p):
        seen.append(Path(p))
        return SimpleNamespace(env=SimpleNamespace(id="pharos-accel-v0", config={"a": 1, "b": 2}))

    monkeypatch.setattr(experiment_config, "load_experiment_config", fake_load)
    assert serve_env.resolve_target(str(path), {"b": 3}) == ("pharos-accel-v0", {"a": 1, "b": 3})
    assert seen == [path]


def test_a_yaml_config_without_experiment_config_is_a_user_error(tmp_path, monkeypatch):
    path = tmp_path / "exp.yaml"
    path.write_text("name: x\n")
    monkeypatch.setitem(sys.modules, "lab.run.experiment", None)
    with pytest.raises(UserError) as caught:
        serve_env.resolve_target(str(path), {})
    assert str(caught.value).startswith(
        f"{path}: serving a YAML experiment config needs lab.run.experiment, which cannot be imported ("
    )


def test_help_shows_examples():
    result = subprocess.run(
        [sys.executable, "-m", "lab.cli", "serve-env", "--help"],
        cwd=ROOT, capture_output=True, text=True, timeout=60, env={**os.environ},
    )  # fmt: skip
    assert result.returncode == 0
    assert "icarus serve-env pharos-accel-v0" in result.stdout
    assert "--token-file F" in result.stdout
