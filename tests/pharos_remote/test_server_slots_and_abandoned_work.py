"""The server's limits on what a client can hold: sockets that never authenticate cannot take the
slots of clients with the token (a handshake deadline and a separate handshake pool), a slow env
creation does not hold up other clients, abandoned requests stop computing, and SIGTERM with
abandoned threads exits 0. Every wait is for a condition (a log line, a reply), never a duration."""

from __future__ import annotations

import signal
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_remote_support import TOY_ID, RawClient, ServerProcess

from pharos_remote import RemoteEnv

TOKEN = "s3cret-token"
ACTION = {"$tuple": [1, {"$nd": ["float32", [2], [0, 0]]}]}


@pytest.fixture
def token_file(tmp_path):
    path = tmp_path / "token"
    path.write_text(TOKEN + "\n")
    return str(path)


def _served(address: str) -> None:
    """A client with the token is served: reset and a step."""
    env = RemoteEnv(address, token=TOKEN)
    try:
        env.reset(seed=0)
        env.step(env.action_space.sample())
    finally:
        env.close()


def test_silent_and_slowloris_sockets_do_not_lock_out_a_client_with_the_token(tmp_path, token_file):
    """20 silent sockets and 5 that send half a frame header, against 2 slots and a handshake pool
    of 4 (the handshake deadline far away, so the pool alone must keep the slots free)."""
    process = ServerProcess(
        TOY_ID, "--token-file", token_file, "--max-connections", "2", "--max-handshakes", "4",
        "--handshake-timeout", "600", log_path=tmp_path / "server.log",
    )  # fmt: skip
    sockets = []
    try:
        for _ in range(20):
            sockets.append(RawClient(process.address, timeout=60))
        for _ in range(5):
            slow = RawClient(process.address, timeout=60)
            slow.send_raw(b"\x00\x00")
            sockets.append(slow)
        _served(process.address)
        _served(process.address)
        # the oldest silent socket was dropped from the full handshake pool, with a reason
        assert sockets[0].recv() == {
            "type": "error",
            "code": "server_busy",
            "message": "server busy: 4 connections in the handshake (the limit)",
            "fatal": True,
        }
        assert sockets[0].at_eof()
    finally:
        for raw in sockets:
            raw.close()
        process.kill()


def test_authenticated_clients_hold_the_slots_and_a_third_is_refused(tmp_path, token_file):
    process = ServerProcess(TOY_ID, "--token-file", token_file, "--max-connections", "2", log_path=tmp_path / "s.log")
    try:
        first, second = RemoteEnv(process.address, token=TOKEN), RemoteEnv(process.address, token=TOKEN)
        third = RawClient(process.address)
        assert third.hello(token=TOKEN) == {
            "type": "error",
            "code": "server_busy",
            "message": "server busy: 2 connections already open (the limit)",
            "fatal": True,
        }
        wrong = RawClient(process.address)
        assert wrong.hello(token="wrong")["code"] == "auth_failed"  # checked before any slot is asked for
        first.close()
        second.close()
    finally:
        process.kill()


@pytest.mark.parametrize("sent", [b"", b"\x00\x00\x00\x10{"], ids=["silent", "half a hello"])
def test_a_socket_that_does_not_complete_its_hello_is_dropped_at_the_handshake_deadline(tmp_path, sent):
    process = ServerProcess(TOY_ID, "--handshake-timeout", "0.5", log_path=tmp_path / "server.log")
    try:
        raw = RawClient(process.address, timeout=60)
        raw.send_raw(sent)
        assert raw.recv() == {
            "type": "error",
            "code": "timeout",
            "message": "no hello within the server's handshake timeout of 0.5 s; closing the connection",
            "fatal": True,
        }
        assert raw.at_eof()
    finally:
        process.kill()


def test_a_slow_env_creation_does_not_hold_up_other_clients_and_is_timed_out(tmp_path):
    """A hello whose env takes 600 s to make: another client is served meanwhile, and the make is
    timed out by the request timeout and stopped."""
    process = ServerProcess(TOY_ID, "--request-timeout", "1", log_path=tmp_path / "server.log")
    try:
        slow = RawClient(process.address, timeout=60)
        slow.send({"type": "hello", "protocol": "icarus-remote-env", "version": 1, "config": {"make_sleep_s": 600}})
        assert "#1 " in process.wait_for_log(": making ", timeout=60)
        other = RawClient(process.address, timeout=60)
        assert other.hello()["type"] == "welcome"
        assert other.request({"type": "reset", "seed": 0})["type"] == "reset_result"
        assert other.request({"type": "step", "action": ACTION})["type"] == "step_result"
        assert slow.recv() == {
            "type": "error",
            "code": "timeout",
            "message": "make did not return within the server's request timeout of 1 s",
            "fatal": True,
        }
        assert "the abandoned make stopped" in process.wait_for_log("the abandoned make stopped", timeout=60)
        other.close()
    finally:
        process.kill()


def test_an_abandoned_step_stops_computing(tmp_path):
    """A step computing in Python for 600 s: after the request timeout its thread is stopped
    (it used to run on, burning CPU, until the step returned)."""
    process = ServerProcess(TOY_ID, "--request-timeout", "0.5", log_path=tmp_path / "server.log")
    try:
        raw = RawClient(process.address, timeout=60)
        assert raw.hello(config={"step_spin_s": 600})["type"] == "welcome"
        assert raw.request({"type": "reset", "seed": 0})["type"] == "reset_result"
        assert raw.request({"type": "step", "action": ACTION})["code"] == "timeout"
        log = process.wait_for_log("the abandoned step stopped", timeout=60)
        assert "#1 127.0.0.1:" in log and ": the abandoned step stopped" in log
        _served_plain(process.address)
        assert process.stop() == 0
    finally:
        process.kill()


def _served_plain(address: str) -> None:
    env = RemoteEnv(address)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    env.close()


@pytest.mark.parametrize("attempt", range(5))
def test_sigterm_with_abandoned_threads_exits_0(tmp_path, attempt):
    """One abandoned step computing in Python (stopped) and one stuck in a 600 s C call (not
    stoppable): SIGTERM still exits 0, every time."""
    process = ServerProcess(TOY_ID, "--request-timeout", "0.5", log_path=tmp_path / "server.log")
    clients = []
    try:
        for config in ({"step_spin_s": 600}, {"step_sleep_s": 600}):
            raw = RawClient(process.address, timeout=60)
            clients.append(raw)
            assert raw.hello(config=config)["type"] == "welcome"
            assert raw.request({"type": "reset", "seed": 0})["type"] == "reset_result"
            assert raw.request({"type": "step", "action": ACTION})["code"] == "timeout"
        process.wait_for_log("the abandoned step stopped", timeout=60)
        assert process.stop(signal.SIGTERM, timeout=60) == 0
        log = process.log()
        assert "server stopped" in log and "FATAL" not in log
        # the thread in its 600 s sleep is still alive: the process exits without finalising
        assert "exiting with 1 connection thread(s) still busy" in log
    finally:
        for raw in clients:
            try:
                raw.close()
            except OSError:
                pass
        process.kill()


def test_the_handshake_limits_are_checked_on_the_command_line(capsys):
    from lab.cli import main

    assert main(["serve-env", "CartPole-v1", "--handshake-timeout", "0"]) == 2
    assert capsys.readouterr().err == "icarus: error: --handshake-timeout: must be positive and finite, got 0.0\n"
    assert main(["serve-env", "CartPole-v1", "--max-handshakes", "0"]) == 2
    assert capsys.readouterr().err == "icarus: error: --max-handshakes: must be at least 1, got 0\n"
