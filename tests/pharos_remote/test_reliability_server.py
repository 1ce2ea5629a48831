"""Issue 17 on the server: every field of every client message fed hostile values, --fixed-config
also gating ``reset(options={"config": ...})``, a wall-time cap on one request, and replies too
large for the client's frame limit refused with a clear error."""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401 - registers pharos-accel-v0 for the local twin

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_remote_support import TOY_ID, RawClient, ServerProcess

from pharos_remote import ProtocolError, RemoteEnv, RemoteEnvCreationError
from pharos_remote.protocol import PROTOCOL_NAME

#: values no field accepts as they are; JSON-encodable (the RawClient sends plain json.dumps)
HOSTILE = [
    {"$nd": ["int64", [2], [1, 1]]},  # a tagged array: `==` on it is ambiguous
    {"$nd": ["float64", [1], ["nan"]]},
    {"$np": ["int64", 1]},  # a numpy scalar equal to the protocol version
    {"$f": "nan"},
    {"$f": "inf"},
    {"$tuple": [1, 2]},
    {"$bytes": "aGVsbG8="},
    {"$dict": [[1, "one"]]},
    {"$nd": ["bool", [0], []]},
    "\ud800",  # a lone surrogate: not encodable as UTF-8
    "x" * 5000,
    "",
    10**40,
    -1,
    0,
    2.5,
    True,
    None,
    [],
    [[[[[[[[[[1]]]]]]]]]],
    {},
    {"nested": {"$nd": ["int8", [1], [1]]}},
]

HELLO_FIELDS = ["protocol", "version", "env_id", "config", "render_mode"]
MESSAGE_FIELDS = {"reset": ["seed", "options"], "step": ["action"], "render": ["extra"], "ping": ["extra"]}

#: the counts the issue's closing note reports
SERVER_FIELD_CASES = len(HOSTILE) * (len(HELLO_FIELDS) + 1 + sum(len(f) for f in MESSAGE_FIELDS.values()))


@pytest.fixture(scope="module")
def cartpole(tmp_path_factory):
    process = ServerProcess("CartPole-v1", log_path=tmp_path_factory.mktemp("hostile") / "server.log")
    yield process
    process.kill()


@pytest.fixture(scope="module")
def token_server(tmp_path_factory):
    folder = tmp_path_factory.mktemp("token")
    (folder / "token").write_text("s3cret-token\n")
    process = ServerProcess("CartPole-v1", "--token-file", str(folder / "token"), log_path=folder / "server.log")
    yield process
    process.kill()


def check_reply(reply, allowed_types, *, fatal_allowed=True):
    assert reply is not None, "the server closed the connection without an error message"
    assert reply["type"] in (*allowed_types, "error"), reply
    if reply["type"] == "error":
        assert reply["code"] != "internal_error", reply
        assert len(reply["message"]) <= 1000
        assert fatal_allowed or not reply["fatal"], reply
    return reply


def assert_still_serves(address):
    local = gym.make("CartPole-v1")
    remote = RemoteEnv(address)
    try:
        assert np.array_equal(local.reset(seed=3)[0], remote.reset(seed=3)[0])
        assert np.array_equal(local.step(1)[0], remote.step(1)[0])
    finally:
        remote.close()


@pytest.mark.parametrize("field", HELLO_FIELDS)
def test_every_hello_field_with_hostile_values_is_a_clean_error(cartpole, field):
    for value in HOSTILE:
        client = RawClient(cartpole.address)
        try:
            hello = {"type": "hello", "protocol": PROTOCOL_NAME, "version": 1, field: value}
            reply = check_reply(client.request(hello), ["welcome"])
            if reply["type"] == "error":
                assert reply["fatal"] and client.at_eof()
        finally:
            client.close()
    assert "internal" not in cartpole.log()
    assert_still_serves(cartpole.address)


def test_hostile_tokens_are_auth_failed(token_server):
    for value in HOSTILE:
        client = RawClient(token_server.address)
        try:
            reply = client.hello(token=value)
            assert reply["type"] == "error" and reply["fatal"], (value, reply)
            assert reply["code"] in ("auth_failed", "bad_message"), (value, reply)
        finally:
            client.close()
    assert "internal" not in token_server.log()
    env = RemoteEnv(token_server.address, token="s3cret-token")
    env.reset(seed=0)
    env.close()


@pytest.mark.parametrize(("kind", "field"), [(k, f) for k, fields in MESSAGE_FIELDS.items() for f in fields])
def test_every_request_field_with_hostile_values_keeps_the_connection(cartpole, kind, field):
    client = RawClient(cartpole.address)
    try:
        assert client.hello()["type"] == "welcome"
        for value in HOSTILE:
            assert client.request({"type": "reset", "seed": 1})["type"] == "reset_result"
            check_reply(client.request({"type": kind, field: value}), [f"{kind}_result", "pong"], fatal_allowed=False)
            assert client.request({"type": "ping"}) == {"type": "pong"}
    finally:
        client.close()
    assert "internal" not in cartpole.log()


# --------------------------------------------------------------------------- --fixed-config


@pytest.fixture(scope="module")
def fixed_pharos(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fixed")
    process = ServerProcess("pharos-accel-v0", "--fixed-config", log_path=folder / "server.log")
    yield process
    process.kill()


def test_fixed_config_refuses_reconfiguration_through_reset_options(fixed_pharos):
    """Issue 17 item 1: a reset with options.config used to reconfigure a --fixed-config server's env."""
    client = RawClient(fixed_pharos.address)
    try:
        assert client.hello()["type"] == "welcome"
        bypass = {"config": {"speed_limit_ftps": 30, "segment_length_ft": 1500}}
        assert client.request({"type": "reset", "seed": 0, "options": bypass}) == {
            "type": "error",
            "code": "config_refused",
            "message": "reset: options.config refused: this server does not accept a client config "
            "(it runs a fixed config)",
            "fatal": False,
        }
        # other reset options, and an explicit null, are not reconfiguration
        assert client.request({"type": "reset", "seed": 0, "options": {}})["type"] == "reset_result"
        assert client.request({"type": "reset", "seed": 0, "options": None})["type"] == "reset_result"
    finally:
        client.close()
    remote = gym.make("pharos-remote-v0", address=fixed_pharos.address, env_id="pharos-accel-v0")
    local = gym.make("pharos-accel-v0")
    try:
        # (a first reset that raises trips gymnasium's passive checker at the first step: reset once first)
        assert np.array_equal(remote.reset(seed=4)[0], local.reset(seed=4)[0])
        with pytest.raises(RemoteEnvCreationError, match="options.config refused"):
            remote.reset(seed=4, options=bypass)
        # the env still runs the server's config: the same trajectory as a local default env
        assert remote.unwrapped.segment_length_ft == local.unwrapped.segment_length_ft
        assert np.array_equal(remote.reset(seed=4)[0], local.reset(seed=4)[0])
        for step in range(30):
            assert np.array_equal(remote.step(step % 3)[0], local.step(step % 3)[0])
    finally:
        remote.close()
        local.close()


def test_without_fixed_config_reset_options_config_is_applied_as_locally(cartpole, tmp_path):
    """Not fixed: ``reset(options={"config": ...})`` is highway-env's reconfiguration, kept."""
    process = ServerProcess("pharos-accel-v0", log_path=tmp_path / "server.log")
    try:
        remote = RemoteEnv(process.address)
        local = gym.make("pharos-accel-v0")
        options = {"config": {"speed_limit_ftps": 30, "segment_length_ft": 1500}}
        assert np.array_equal(remote.reset(seed=2, options=options)[0], local.reset(seed=2, options=options)[0])
        for _ in range(20):
            assert np.array_equal(remote.step(2)[0], local.step(2)[0])
        remote.close()
        local.close()
    finally:
        process.kill()


# --------------------------------------------------------------------------- wall time of one request


def test_a_request_that_runs_too_long_closes_its_connection_and_frees_the_slot(tmp_path):
    """Issue 17 item 2: a step that never returns used to hold a thread and a connection slot."""
    process = ServerProcess(
        TOY_ID, "--request-timeout", "0.5", "--max-connections", "1", log_path=tmp_path / "server.log"
    )
    try:
        slow = RawClient(process.address)
        assert slow.hello(config={"step_sleep_s": 600})["type"] == "welcome"
        assert slow.request({"type": "reset", "seed": 0})["type"] == "reset_result"
        assert slow.request({"type": "step", "action": {"$tuple": [1, {"$nd": ["float32", [2], [0, 0]]}]}}) == {
            "type": "error",
            "code": "timeout",
            "message": "step did not return within the server's request timeout of 0.5 s",
            "fatal": True,
        }
        assert slow.at_eof()
        slow.close()
        assert "step still running after 0.5 s; abandoning it and its env" in process.wait_for_log("abandoning")
        # the only slot is free again: a well-behaved client is served
        env = RemoteEnv(process.address)
        env.reset(seed=0)
        env.step(env.action_space.sample())
        env.close()
        assert process.stop() == 0  # the abandoned (daemon) thread does not keep the server alive
    finally:
        process.kill()


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf"])
def test_bad_request_timeout_is_a_one_line_error(value, capsys):
    from lab.cli import main

    assert main(["serve-env", "CartPole-v1", "--request-timeout", value]) == 2
    assert (
        capsys.readouterr().err
        == f"icarus: error: --request-timeout: must be positive and finite, got {float(value)}\n"
    )


@pytest.mark.parametrize(
    ("env_config", "message"),
    [
        ('{"max_lap_time_s": ' + "9" * 5000 + "}", "--env-config: not valid JSON: an integer of more than 4300 digits"),
        ("[" * 30000 + "]" * 30000, "--env-config: not valid JSON: nested too deeply"),
        ('{"policy_frequency": 1e-300}', "cannot serve 'pharos-accel-v0': ConfigError: policy_frequency "
         "must be in [0.001, 1000], got 1e-300"),
    ],
)  # fmt: skip
def test_bad_env_configs_on_the_command_line_are_one_line(env_config, message, capsys):
    from lab.cli import main

    assert main(["serve-env", "pharos-accel-v0", "--env-config", env_config, "--port", "0"]) == 2
    assert capsys.readouterr().err == f"icarus: error: {message}\n"


# --------------------------------------------------------------------------- replies over the client's limit


def test_a_reply_over_the_frame_limit_is_a_clear_error(monkeypatch):
    """Issue 17 item 13: a render frame larger than the client's 64 MiB limit used to be sent, and
    the client dropped the connection. (The limit is lowered here; the toy's frame is 2304 bytes.)"""
    import pharos_remote.server as server_module
    from pharos_remote.server import EnvServer

    monkeypatch.setattr(server_module, "MAX_REPLY_BYTES", 2000)
    with EnvServer(TOY_ID.split(":")[1], port=0, max_request_bytes=1000) as server:
        host, port = server.address
        env = RemoteEnv(f"{host}:{port}", render_mode="rgb_array")
        try:
            env.reset(seed=0)
            with pytest.raises(ProtocolError, match=r"render: the reply of \d+ bytes exceeds the client's limit of 2000 "
                               r"bytes \(a smaller screen_width / screen_height gives smaller frames\)"):  # fmt: skip
                env.render()
            env.step(env.action_space.sample())  # not fatal: the episode goes on
        finally:
            env.close()


@pytest.mark.slow
def test_the_largest_allowed_pharos_frame_is_a_clear_error_not_a_dropped_connection():
    """4096 x 4096 (the largest screen the env allows) encodes to 66 bytes over the 64 MiB limit."""
    from pharos_remote.server import EnvServer

    with EnvServer("pharos-accel-v0", {"screen_width": 4096, "screen_height": 4096}, port=0) as server:
        host, port = server.address
        env = RemoteEnv(f"{host}:{port}", render_mode="rgb_array", timeout=120)
        try:
            env.reset(seed=0)
            with pytest.raises(ProtocolError, match=r"render: the reply of 67108930 bytes exceeds the client's limit"):
                env.render()
            env.step(0)  # still connected, the episode goes on
        finally:
            env.close()
