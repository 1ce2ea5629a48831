"""Shared by the tests/test_remote_*.py files: a toy env that exercises every space and value type
the protocol carries, and :class:`ServerProcess`, an ``icarus serve-env`` subprocess on a free
loopback port that is always killed.

The server subprocess imports this module through the gymnasium id ``test_remote_support:Toy-v0``
(PYTHONPATH includes tests/), so nothing here imports pytest at module level.
"""

from __future__ import annotations

import json
import os
import re
import select
import signal
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parents[1]
# The checkout's root, put on the server's PYTHONPATH: were it tests/, its icarus/ test folder would be
# imported as a namespace package in place of the project's icarus (an editable install loses to it).
assert (ROOT / "pyproject.toml").is_file(), ROOT
TOY_ID = "test_remote_support:Toy-v0"
STARTUP_TIMEOUT = 30.0


class ToyEnv(gym.Env):
    """Dict observations of every supported space, a Tuple action, an info full of awkward values.

    ``config`` keys: ``horizon`` (steps before truncation), ``noise``, ``step_sleep_s`` (a step
    that takes that long, in one C call: the server's request timeout), ``step_spin_s`` (a step
    that computes in Python for that long: work the server must stop), ``make_sleep_s`` (a
    constructor that takes that long, in short sleeps). ``reset(options=
    {"explode": True})`` makes the next step raise RuntimeError("toy env exploded").
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 7}
    percept_names = ("x", "y")

    def __init__(self, config=None, render_mode=None):
        self.config = {"horizon": 12, "noise": 0.25, "step_sleep_s": 0.0, "step_spin_s": 0.0, "make_sleep_s": 0.0}
        for key, value in (config or {}).items():
            if key not in self.config:
                raise ValueError(f"unknown config key {key!r}")
            self.config[key] = value
        _sliced_sleep(self.config["make_sleep_s"])
        self.render_mode = render_mode
        self.observation_space = spaces.Dict(
            {
                "pos": spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float32),
                "mode": spaces.Discrete(3, start=-1),
                "flags": spaces.MultiBinary(3),
                "grid": spaces.MultiDiscrete([3, 4], start=[1, 0]),
                "pair": spaces.Tuple((spaces.Discrete(2), spaces.Box(0.0, 1.0, shape=(1,), dtype=np.float64))),
            }
        )
        self.action_space = spaces.Tuple((spaces.Discrete(3), spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)))
        self._pos = np.zeros(2, dtype=np.float32)
        self._t = 0
        self._explode = False

    def _obs(self):
        return {
            "pos": self._pos.copy(),
            "mode": int(self._t % 3) - 1,
            "flags": (self.np_random.random(3) < 0.5).astype(np.int8),
            "grid": np.array([1 + self._t % 3, self._t % 4], dtype=np.int64),
            "pair": (int(self._t % 2), np.array([self.np_random.random()], dtype=np.float64)),
        }

    def _info(self):
        return {
            "t": self._t,
            "np_float": np.float32(self._pos[0]),
            "np_int": np.int64(self._t),
            "np_bool": np.bool_(self._t % 2 == 0),
            "array": self._pos * 2,
            "tuple": (1, "two", 3.0),
            "nested": {"inf": float("inf"), "neg_inf": -np.inf, "list": [0.1, None, True]},
            "int_keys": {0: "zero", 1: "one"},
            "lookalike": {"$nd": "not a tag"},
            "text": "ünïcode",
        }

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._pos = self.np_random.normal(size=2).astype(np.float32)
        self._t = 0
        self._explode = bool((options or {}).get("explode", False))
        return self._obs(), self._info()

    def step(self, action):
        if self._explode:
            raise RuntimeError("toy env exploded")
        if self.config["step_sleep_s"]:
            time.sleep(self.config["step_sleep_s"])
        _spin(self.config["step_spin_s"])
        choice, push = action
        noise = self.np_random.normal(size=2) * self.config["noise"]
        self._pos = (self._pos + np.asarray(push, dtype=np.float32) * (choice - 1) + noise).astype(np.float32)
        self._t += 1
        reward = float(-np.abs(self._pos).sum())
        terminated = bool(np.abs(self._pos).max() > 4.0)
        truncated = self._t >= self.config["horizon"]
        return self._obs(), reward, terminated, truncated, self._info()

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        frame = np.zeros((24, 32, 3), dtype=np.uint8)
        frame[..., 0] = self._t * 10 % 256
        frame[:, : int(np.clip(self._pos[0] * 4 + 16, 0, 32)), 1] = 255
        return frame


def _sliced_sleep(seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        time.sleep(0.01)


def _spin(seconds: float) -> None:
    """Compute in Python (a CPU-bound step) for ``seconds``."""
    end = time.monotonic() + seconds
    total = 0
    while time.monotonic() < end:
        for i in range(1000):
            total += i * i


if "Toy-v0" not in gym.registry:
    gym.register("Toy-v0", entry_point=ToyEnv)


# --------------------------------------------------------------------------- server subprocess


class ServerProcess:
    """``icarus serve-env ARGS --port 0`` in a subprocess; ``address`` is the bound host:port.

    stderr (the server's log) goes to a file, read with :meth:`log`. :meth:`stop` sends a signal
    and waits; :meth:`kill` (also the fixture finaliser) makes sure nothing is left running.
    """

    def __init__(self, *args: str, log_path: Path, port: int = 0, extra_env: dict | None = None) -> None:
        self.args = args
        self.log_path = log_path
        self._log_file = open(log_path, "wb")
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join([str(TESTS), str(ROOT), env.get("PYTHONPATH", "")])
        env.update(extra_env or {})
        command = [sys.executable, "-m", "lab.cli", "serve-env", *args, "--port", str(port)]
        self.proc = subprocess.Popen(
            command, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=self._log_file, stdin=subprocess.DEVNULL
        )
        self.line = self._read_line(STARTUP_TIMEOUT)
        match = re.search(r" on (\S+):(\d+) \(protocol", self.line)
        if not match:
            self.kill()
            raise RuntimeError(f"server did not start: stdout {self.line!r}; log:\n{self.log()}")
        self.host, self.port = match.group(1), int(match.group(2))
        self.address = f"{self.host}:{self.port}"

    def _read_line(self, timeout: float) -> str:
        deadline = time.monotonic() + timeout
        data = b""
        fd = self.proc.stdout.fileno()
        while b"\n" not in data and time.monotonic() < deadline:
            ready, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
            if not ready:
                break
            chunk = os.read(fd, 4096)
            if not chunk:
                break
            data += chunk
        return data.decode("utf-8", "replace").strip()

    def log(self) -> str:
        if not self._log_file.closed:
            self._log_file.flush()
        return self.log_path.read_text(encoding="utf-8", errors="replace")

    def wait_for_log(self, text: str, timeout: float = 10.0) -> str:
        """The log once it contains ``text`` (or as it is after ``timeout`` s)."""
        deadline = time.monotonic() + timeout
        while True:
            log = self.log()
            if text in log or time.monotonic() > deadline:
                return log
            time.sleep(0.02)

    def stop(self, sig: int = signal.SIGTERM, timeout: float = 15.0) -> int | None:
        """Send ``sig`` and wait up to ``timeout`` s; the exit status (None if it had to be killed)."""
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.kill()
                return None
        self._close_files()
        return self.proc.returncode

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                pass
        self._close_files()

    def _close_files(self) -> None:
        if self.proc.stdout and not self.proc.stdout.closed:
            self.proc.stdout.close()
        if not self._log_file.closed:
            self._log_file.close()


# --------------------------------------------------------------------------- raw protocol client


class RawClient:
    """A bare socket speaking (or deliberately mis-speaking) the protocol, with timeouts."""

    def __init__(self, address: str, timeout: float = 10.0) -> None:
        host, port = address.rsplit(":", 1)
        self.sock = socket.create_connection((host, int(port)), timeout=timeout)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)

    def send_raw(self, data: bytes) -> None:
        self.sock.sendall(data)

    def send_payload(self, payload: bytes) -> None:
        self.sock.sendall(struct.pack(">I", len(payload)) + payload)

    def send(self, message: dict) -> None:
        self.send_payload(json.dumps(message).encode())

    def _recv_exact(self, n: int) -> bytes | None:
        data = b""
        while len(data) < n:
            chunk = self.sock.recv(n - len(data))
            if not chunk:
                return None
            data += chunk
        return data

    def recv(self):
        """The next message as plain JSON (tags not decoded), or None at end of stream."""
        header = self._recv_exact(4)
        if header is None:
            return None
        payload = self._recv_exact(struct.unpack(">I", header)[0])
        return None if payload is None else json.loads(payload)

    def request(self, message: dict):
        self.send(message)
        return self.recv()

    def hello(self, **fields) -> dict:
        message = {"type": "hello", "protocol": "icarus-remote-env", "version": 1, **fields}
        return self.request(message)

    def at_eof(self) -> bool:
        """True if the server closed the connection (reads and discards anything before EOF)."""
        try:
            while True:
                chunk = self.sock.recv(65536)
                if not chunk:
                    return True
        except (ConnectionResetError, BrokenPipeError):
            return True
        except TimeoutError:
            return False

    def close(self) -> None:
        self.sock.close()
