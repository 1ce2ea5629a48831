"""Bad input never takes the server down: each case gets a clear error (or a closed connection)
and a log line, and the server still serves a good client afterwards."""

from __future__ import annotations

import select
import socket
import struct
import sys
import threading
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_remote_support import RawClient, ServerProcess

from pharos_remote import (
    AuthenticationError,
    InvalidActionError,
    ProtocolError,
    RemoteConnectionError,
    RemoteEnv,
    RemoteEnvCreationError,
    ResetNeededError,
    ServerBusyError,
)


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    process = ServerProcess("CartPole-v1", log_path=tmp_path_factory.mktemp("bad") / "server.log")
    yield process
    process.kill()


@pytest.fixture(scope="module")
def token_server(tmp_path_factory):
    folder = tmp_path_factory.mktemp("token")
    (folder / "token").write_text("s3cret-token\n")
    process = ServerProcess("CartPole-v1", "--token-file", str(folder / "token"), log_path=folder / "server.log")
    yield process
    process.kill()


@pytest.fixture(scope="module")
def impatient_server(tmp_path_factory):
    folder = tmp_path_factory.mktemp("idle")
    process = ServerProcess("CartPole-v1", "--idle-timeout", "0.5", log_path=folder / "server.log")
    yield process
    process.kill()


@pytest.fixture(scope="module")
def small_server(tmp_path_factory):
    folder = tmp_path_factory.mktemp("small")
    process = ServerProcess("CartPole-v1", "--max-connections", "2", log_path=folder / "server.log")
    yield process
    process.kill()


@pytest.fixture
def raw(server):
    client = RawClient(server.address)
    yield client
    client.close()


def assert_serves(server, **kwargs):
    """A good client still gets the exact local trajectory from this server."""
    local = gym.make("CartPole-v1")
    remote = RemoteEnv(server.address, **kwargs)
    try:
        expected = [local.reset(seed=9)[0]] + [local.step(i % 2)[0] for i in range(5)]
        got = [remote.reset(seed=9)[0]] + [remote.step(i % 2)[0] for i in range(5)]
        assert all(np.array_equal(a, b) and b.dtype == np.float32 for a, b in zip(expected, got))
    finally:
        remote.close()
        local.close()


def error(code, message, fatal):
    return {"type": "error", "code": code, "message": message, "fatal": fatal}


def ready(raw):
    assert raw.hello()["type"] == "welcome"
    assert raw.request({"type": "reset", "seed": 9})["type"] == "reset_result"


# --------------------------------------------------------------------------- malformed input


def test_malformed_json_mid_episode_is_an_error_and_the_episode_continues(server, raw):
    ready(raw)
    raw.send_payload(b"{not json")
    assert raw.recv() == error("bad_message", "malformed message: not valid JSON: Expecting property name "
                               "enclosed in double quotes at line 1 column 2", False)  # fmt: skip
    raw.send_payload(b"\xff\xfe")
    assert raw.recv() == error("bad_message", "malformed message: not UTF-8: invalid start byte at byte 0", False)
    raw.send_payload(b"[1, 2]")
    assert raw.recv() == error("bad_message", "a message must be a JSON object with a string 'type'", False)
    raw.send({"type": "step", "action": {"$nd": ["int64", [3], [1, 2]]}})
    assert raw.recv() == error("bad_message", "malformed message: $nd: 2 elements do not fill shape [3]", False)
    # the episode is untouched: the next step is the local env's first step
    local = gym.make("CartPole-v1")
    local.reset(seed=9)
    expected = local.step(1)[0].tolist()
    reply = raw.request({"type": "step", "action": 1})
    assert reply["type"] == "step_result" and reply["obs"]["$nd"][2] == expected
    assert "bad_message error: malformed message: not UTF-8" in server.log()
    assert_serves(server)


def test_unknown_message_type_is_an_error_and_the_connection_stays(server, raw):
    ready(raw)
    assert raw.request({"type": "dance"}) == error(
        "unknown_type", "unknown message type 'dance'; expected one of: close, ping, render, reset, step", False
    )
    assert raw.request({"type": "ping"}) == {"type": "pong"}
    assert "unknown_type error: unknown message type 'dance'" in server.log()
    assert_serves(server)


def test_oversized_frame_is_refused_and_the_connection_closed(server, raw):
    ready(raw)
    raw.send_raw(struct.pack(">I", 2 << 20))
    assert raw.recv() == error("frame_too_large", "frame of 2097152 bytes exceeds the limit of 1048576 bytes", True)
    assert raw.at_eof()
    assert "frame_too_large error: frame of 2097152 bytes exceeds the limit of 1048576 bytes (closing)" in server.log()
    assert_serves(server)


def test_a_frame_just_under_the_limit_is_read_and_answered(server, raw):
    ready(raw)
    payload = b'{"type":"ping","pad":"' + b"x" * ((1 << 20) - 30) + b'"}'
    assert len(payload) <= 1 << 20
    raw.send_payload(payload)
    assert raw.recv() == {"type": "pong"}


@pytest.mark.parametrize(
    ("hello", "code", "message"),
    [
        ({"type": "step", "action": 0}, "not_ready", "expected a 'hello' message first, got 'step'"),
        ({"type": "hello", "protocol": "icarus-remote-env", "version": 2}, "version_mismatch",
         "client speaks protocol version 2, server speaks version 1"),
        ({"type": "hello", "protocol": "http", "version": 1}, "bad_message",
         "hello: protocol must be 'icarus-remote-env', got 'http'"),
        ({"type": "hello", "protocol": "icarus-remote-env", "version": 1, "render_mode": "human"},
         "bad_render_mode", "render_mode must be null or 'rgb_array', got 'human'"),
        ({"type": "hello", "protocol": "icarus-remote-env", "version": 1, "config": [1]}, "bad_message",
         "hello: config must be an object or null, got list"),
    ],
)  # fmt: skip
def test_bad_handshakes_get_an_error_and_a_closed_connection(server, raw, hello, code, message):
    assert raw.request(hello) == error(code, message, True)
    assert raw.at_eof()
    assert f"{code} error: {message} (closing)" in server.log()
    assert_serves(server)


def test_malformed_first_frame_closes_the_connection(server, raw):
    raw.send_payload(b"GET / HTTP/1.1")
    assert raw.recv() == error("bad_message", "malformed message: not valid JSON: Expecting value at line 1 column 1",
                               True)  # fmt: skip
    assert raw.at_eof()
    assert_serves(server)


def test_bad_reset_arguments_are_errors(server, raw):
    raw.hello()
    assert raw.request({"type": "reset", "seed": "abc"}) == error(
        "bad_message", "reset: seed must be an integer or null, got 'abc'", False
    )
    assert raw.request({"type": "reset", "options": 3}) == error(
        "bad_message", "reset: options must be an object or null, got int", False
    )
    assert raw.request({"type": "reset", "seed": 1})["type"] == "reset_result"


# --------------------------------------------------------------------------- protocol misuse through RemoteEnv


def test_step_before_reset(server, raw):
    raw.hello()
    assert raw.request({"type": "step", "action": 0}) == error(
        "reset_needed", "step before reset: call reset() first", False
    )
    env = RemoteEnv(server.address)
    with pytest.raises(ResetNeededError) as caught:
        env.step(0)
    assert str(caught.value) == f"{server.address}: step before reset: call reset() first"
    assert isinstance(caught.value, gym.error.ResetNeeded) and not caught.value.fatal
    env.reset(seed=0)
    env.step(0)
    env.close()


def test_out_of_range_actions_are_refused_and_lose_nothing(server):
    local = gym.make("CartPole-v1")
    remote = RemoteEnv(server.address)
    local.reset(seed=4)
    remote.reset(seed=4)
    bad_actions = [(2, "2"), (np.int64(-1), "np.int64(-1)"), ("left", "'left'"), (0.5, "0.5"), ([0], "[0]")]
    for i, (bad, shown) in enumerate(bad_actions):
        with pytest.raises(InvalidActionError) as caught:
            remote.step(bad)
        assert str(caught.value) == f"{server.address}: action {shown} is not in the action space Discrete(2)"
        assert np.array_equal(remote.step(i % 2)[0], local.step(i % 2)[0])
    remote.close()
    assert "invalid_action error: action 'left' is not in the action space Discrete(2)" in server.log()


def test_client_disconnecting_mid_episode_or_mid_frame_is_logged(server):
    raw = RawClient(server.address)
    ready(raw)
    for action in (0, 1, 0):
        assert raw.request({"type": "step", "action": action})["type"] == "step_result"
    raw.close()
    assert "client disconnected mid-episode after 3 steps" in server.wait_for_log("mid-episode after 3 steps")
    raw = RawClient(server.address)
    raw.hello()
    raw.send_raw(struct.pack(">I", 100) + b'{"type":')
    raw.close()
    assert "client disconnected in the middle of a frame" in server.wait_for_log("in the middle of a frame")
    assert_serves(server)


def test_connection_refused_is_a_clear_connection_error():
    probe = socket.socket()
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()  # nothing listens there now
    with pytest.raises(RemoteConnectionError) as caught:
        RemoteEnv(f"127.0.0.1:{port}", timeout=5)
    assert str(caught.value) == f"127.0.0.1:{port}: cannot connect: Connection refused"


# --------------------------------------------------------------------------- tokens


def test_token_is_required_and_checked(token_server):
    with pytest.raises(AuthenticationError) as caught:
        RemoteEnv(token_server.address)
    assert str(caught.value) == f"{token_server.address}: authentication failed: this server requires a token"
    with pytest.raises(AuthenticationError) as caught:
        RemoteEnv(token_server.address, token="s3cret-tokeN")
    assert str(caught.value) == f"{token_server.address}: authentication failed: wrong token"
    assert "auth_failed error: authentication failed: wrong token (closing)" in token_server.log()
    assert "s3cret" not in token_server.log()
    assert_serves(token_server, token="s3cret-token")


def test_token_file_on_the_client(token_server, tmp_path):
    (tmp_path / "t").write_text("s3cret-token\n")
    env = RemoteEnv(token_server.address, token_file=tmp_path / "t")
    env.reset(seed=0)
    env.close()


# --------------------------------------------------------------------------- stalls


def wait_until_closed_by_server(sock, timeout=10.0):
    """Block (bounded) until the server has sent something / closed: the idle timeout fired."""
    readable, _, _ = select.select([sock], [], [], timeout)
    assert readable, "the server did not time the connection out"


def test_stalled_clients_are_timed_out(impatient_server):
    message = "no complete request within 0.5 s; closing the connection"
    idle = RawClient(impatient_server.address)
    idle.hello()
    assert idle.recv() == error("timeout", message, True)  # blocks until the server gives up
    assert idle.at_eof()
    trickle = RawClient(impatient_server.address)
    trickle.hello()
    trickle.send_raw(struct.pack(">I", 50) + b'{"ty')  # half a frame, then nothing
    assert trickle.recv() == error("timeout", message, True)
    assert trickle.at_eof()
    idle.close()
    trickle.close()
    assert f"timeout error: {message} (closing)" in impatient_server.log()


def test_remote_env_reports_a_server_timeout_and_reconnects(impatient_server):
    env = RemoteEnv(impatient_server.address)
    env.reset(seed=0)
    wait_until_closed_by_server(env._sock)
    with pytest.raises(RemoteConnectionError) as caught:
        env.step(0)
    assert str(caught.value) == (
        f"{impatient_server.address}: no complete request within 0.5 s; closing the connection"
    )
    assert caught.value.code == "timeout" and caught.value.fatal
    with pytest.raises(RemoteConnectionError, match="not connected"):
        env.step(0)
    env.reconnect()
    env.reset(seed=0)
    env.step(0)
    env.close()


# --------------------------------------------------------------------------- limits


def test_max_connections(small_server):
    first, second = RemoteEnv(small_server.address), RemoteEnv(small_server.address)
    with pytest.raises(ServerBusyError) as caught:
        RemoteEnv(small_server.address)
    assert str(caught.value) == f"{small_server.address}: server busy: 2 connections already open (the limit)"
    assert "refusing" in small_server.log()
    first.reset(seed=0)
    second.close()
    third = RemoteEnv(small_server.address)  # the freed slot
    third.reset(seed=0)
    first.step(0)
    third.close()
    first.close()


# --------------------------------------------------------------------------- misbehaving servers


class FakeServer:
    """A one-connection loopback server that answers the hello with ``reply`` bytes (or nothing)."""

    def __init__(self, reply: bytes | None):
        self.listener = socket.create_server(("127.0.0.1", 0))
        self.listener.settimeout(10)
        self.address = f"127.0.0.1:{self.listener.getsockname()[1]}"
        self.reply = reply
        self.done = threading.Event()
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def run(self):
        try:
            conn, _ = self.listener.accept()
        except OSError:
            return
        with conn:
            conn.settimeout(10)
            conn.recv(65536)
            if self.reply is not None:
                conn.sendall(self.reply)
            self.done.wait(10)

    def close(self):
        self.done.set()
        self.thread.join(10)
        self.listener.close()


def frame(payload: bytes) -> bytes:
    return struct.pack(">I", len(payload)) + payload


@pytest.mark.parametrize(
    ("reply", "exception", "message"),
    [
        (frame(b'{"type":"error","code":"version_mismatch","message":"speak v9","fatal":true}'),
         ProtocolError, "speak v9"),
        (struct.pack(">I", 128 << 20), RemoteConnectionError,
         "bad frame from the server: frame of 134217728 bytes exceeds the limit of 67108864 bytes; call reconnect()"),
        (struct.pack(">I", 9) + b'{"type":1', RemoteConnectionError,
         "bad frame from the server: not valid JSON: Expecting ',' delimiter at line 1 column 10; call reconnect()"),
        (frame(b'{"type":"pong"}'), RemoteConnectionError,
         "expected a 'welcome' reply, got 'pong'; call reconnect()"),
        (None, RemoteConnectionError, "no reply within 0.3 s; call reconnect()"),
    ],
)  # fmt: skip
def test_client_raises_clearly_on_a_misbehaving_server(reply, exception, message):
    fake = FakeServer(reply)
    try:
        with pytest.raises(exception) as caught:
            RemoteEnv(fake.address, timeout=0.3)
        if message is not None:
            assert str(caught.value) == f"{fake.address}: {message}"
    finally:
        fake.close()


def test_client_side_argument_errors():
    with pytest.raises(ValueError, match=r"^RemoteEnv render_mode must be None or 'rgb_array', got 'human'$"):
        RemoteEnv("127.0.0.1:1", render_mode="human")
    with pytest.raises(ValueError, match=r"^address must be 'host:port' or \(host, port\), got 'nowhere'$"):
        RemoteEnv("nowhere")


def test_wrong_env_id_through_gym_make(server):
    import envs  # noqa: F401 - registers pharos-remote-v0

    with pytest.raises(RemoteEnvCreationError) as caught:
        gym.make("pharos-remote-v0", address=server.address, env_id="pharos-accel-v0")
    assert str(caught.value) == f"{server.address}: this server serves 'CartPole-v1', not 'pharos-accel-v0'"
