"""A gymnasium environment whose simulation runs in an ``icarus serve-env`` server.

>>> env = RemoteEnv("127.0.0.1:5780", env_id="pharos-accel-v0", config={"lanes": 1})  # doctest: +SKIP
>>> obs, info = env.reset(seed=0)  # doctest: +SKIP

Spaces, ``reset``/``step`` results (values, dtypes, tuples), seeding and ``render()`` frames are
those of the server's environment; only the transport differs. Errors raise subclasses of
:class:`~pharos_remote.errors.RemoteEnvError` naming the cause; after a fatal one (connection lost,
server timeout or shutdown) every call raises :class:`RemoteConnectionError` until
:meth:`RemoteEnv.reconnect`, which starts a fresh server-side environment (reset it).
"""

from __future__ import annotations

import select
import socket
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from envs.laps import lap_completed
from pharos_remote import codec
from pharos_remote.errors import ProtocolError, RemoteConnectionError, error_for_code
from pharos_remote.protocol import (
    EXPORTED_ATTRIBUTES,
    MAX_REPLY_BYTES,
    PROTOCOL_NAME,
    PROTOCOL_VERSION,
    ConnectionClosed,
    FrameReader,
    FrameTooLarge,
    encode_frame,
    format_address,
    parse_address,
)

__all__ = ["RemoteEnv"]


class RemoteEnv(gym.Env):
    """The environment served at ``address`` (``"host:port"`` or ``(host, port)``).

    Args:
        address: where ``icarus serve-env`` listens.
        env_id: if given, the server must serve exactly this id (a safety check).
        config: a mapping layered (top-level keys) over the server's env config for this
            connection's environment; refused by a server started with ``--fixed-config``.
        token: the server's shared token, if it requires one (``token_file``: read it from a file).
        render_mode: ``None`` or ``"rgb_array"`` (frames are sent as raw uint8 bytes).
        timeout: seconds to wait for the connection and for each reply.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        address: str | tuple[str, int],
        env_id: str | None = None,
        config: Mapping[str, Any] | None = None,
        token: str | None = None,
        render_mode: str | None = None,
        timeout: float = 30.0,
        token_file: str | Path | None = None,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"RemoteEnv render_mode must be None or 'rgb_array', got {render_mode!r}")
        if config is not None and not isinstance(config, Mapping):
            raise TypeError(f"config must be a mapping or None, got {type(config).__name__}")
        if not timeout or timeout <= 0:
            raise ValueError(f"timeout must be a positive number of seconds, got {timeout!r}")
        if token_file is not None:
            if token is not None:
                raise ValueError("give token or token_file, not both")
            token = Path(token_file).expanduser().read_text(encoding="utf-8").strip()
        self.host, self.port = parse_address(address)
        self.address = format_address(self.host, self.port)
        self.render_mode = render_mode
        self.timeout = float(timeout)
        self.remote_env_id: str | None = None
        self._hello = {
            "type": "hello",
            "protocol": PROTOCOL_NAME,
            "version": PROTOCOL_VERSION,
            "token": token,
            "env_id": env_id,
            "config": codec.encode_value(dict(config)) if config else None,
            "render_mode": render_mode,
        }
        self._sock: socket.socket | None = None
        self._reader: FrameReader | None = None
        self._closed_reason = "not connected"
        self._connect()

    # ------------------------------------------------------------------ connection

    def _connect(self) -> None:
        try:
            sock = socket.create_connection((self.host, self.port), timeout=self.timeout)
        except OSError as error:
            raise RemoteConnectionError(
                f"{self.address}: cannot connect: {error.strerror or error}", code="connect_failed", fatal=True
            ) from None
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._sock = sock
        self._reader = FrameReader(sock, MAX_REPLY_BYTES)
        welcome = self._request(self._hello, "welcome")
        try:
            self.observation_space = codec.decode_space(welcome["observation_space"])
            self.action_space = codec.decode_space(welcome["action_space"])
        except (KeyError, codec.CodecError) as error:
            self._drop(f"bad welcome: {error}")
            raise ProtocolError(
                f"{self.address}: bad welcome message: {error}", code="bad_message", fatal=True
            ) from None
        self.remote_env_id = welcome.get("env_id")
        remote_metadata = welcome.get("metadata") or {}
        self.metadata = dict(type(self).metadata)
        if "render_fps" in remote_metadata:
            self.metadata["render_fps"] = remote_metadata["render_fps"]
        if "rgb_array" not in (remote_metadata.get("render_modes") or ()):
            self.metadata["render_modes"] = []
        for name, value in (welcome.get("attributes") or {}).items():
            if name in EXPORTED_ATTRIBUTES:
                setattr(self, name, value)

    def _drop(self, reason: str) -> None:
        """Forget the connection (without talking to the server)."""
        self._closed_reason = reason
        sock, self._sock, self._reader = self._sock, None, None
        if sock is not None:
            try:
                sock.close()
            except OSError:
                pass

    @property
    def connected(self) -> bool:
        return self._sock is not None

    def reconnect(self) -> None:
        """Close the current connection (if any) and open a new one: a fresh env, reset it next."""
        self._drop("reconnecting")
        self._connect()

    def _lost(self, message: str, code: str) -> RemoteConnectionError:
        self._drop(message)
        return RemoteConnectionError(f"{self.address}: {message}; call reconnect()", code=code, fatal=True)

    def _raise_error(self, reply: dict) -> None:
        code = str(reply.get("code", "error"))
        message = f"{self.address}: {reply.get('message', 'unspecified error')}"
        fatal = bool(reply.get("fatal", False))
        error = error_for_code(code, message, fatal, str(reply.get("remote_type", "")))
        if fatal:
            self._drop(message)
        raise error

    def _check_unsolicited(self) -> None:
        """Before a request: has the server already said goodbye (idle timeout, shutdown)?"""
        if self._reader.pending() or select.select([self._sock], [], [], 0)[0]:
            try:
                reply = self._reader.read_message()
            except (ConnectionClosed, OSError):
                raise self._lost("the server closed the connection", "connection_lost") from None
            except (FrameTooLarge, codec.CodecError) as error:
                raise self._lost(f"bad frame from the server: {error}", "bad_frame") from None
            if isinstance(reply, dict) and reply.get("type") == "error":
                self._raise_error(reply)
            raise self._lost(
                f"unexpected {reply.get('type') if isinstance(reply, dict) else reply!r} message", "bad_message"
            )

    def _request(self, message: dict, expected: str) -> dict:
        if self._sock is None:
            raise RemoteConnectionError(
                f"{self.address}: not connected ({self._closed_reason}); call reconnect()",
                code="not_connected",
                fatal=True,
            )
        self._check_unsolicited()
        try:
            self._sock.sendall(encode_frame(message))
            reply = self._reader.read_message()
        except TimeoutError:
            raise self._lost(f"no reply within {self.timeout:g} s", "timeout") from None
        except ConnectionClosed:
            raise self._lost("the server closed the connection", "connection_lost") from None
        except OSError as error:
            raise self._lost(f"connection lost: {error.strerror or error}", "connection_lost") from None
        except (FrameTooLarge, codec.CodecError) as error:
            raise self._lost(f"bad frame from the server: {error}", "bad_frame") from None
        kind = reply.get("type") if isinstance(reply, dict) else None
        if kind == expected:
            return reply
        if kind == "error":
            self._raise_error(reply)
        raise self._lost(f"expected a {expected!r} reply, got {kind!r}", "bad_message")

    # ------------------------------------------------------------------ gymnasium API

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if isinstance(seed, np.integer):
            seed = int(seed)
        super().reset(seed=seed)  # keeps self.np_random consistent with a local env's seeding
        message = {"type": "reset", "seed": seed, "options": None if options is None else codec.encode_value(options)}
        reply = self._request(message, "reset_result")
        return reply["obs"], reply["info"]

    def step(self, action: Any):
        reply = self._request({"type": "step", "action": codec.encode_value(action)}, "step_result")
        return reply["obs"], reply["reward"], reply["terminated"], reply["truncated"], reply["info"]

    def render(self):
        return self._request({"type": "render"}, "render_result")["frame"]

    def lap_completed(self, info: dict) -> bool:
        """The Pharos/R lap rule (``envs.laps``) on the served env's segment length, when it sent one."""
        return lap_completed(info, getattr(self, "segment_length_ft", None))

    def ping(self) -> None:
        """One round trip (raises if the server is gone)."""
        self._request({"type": "ping"}, "pong")

    def close(self) -> None:
        """End the server-side environment and the connection (idempotent)."""
        sock = self._sock
        if sock is not None:
            try:
                sock.settimeout(min(self.timeout, 5.0))
                self._request({"type": "close"}, "closed")
                # wait for the server's end of the connection: its slot is free once we see EOF
                while self._sock is not None and self._sock.recv(4096):
                    pass
            except Exception:
                pass
            self._drop("closed")
        super().close()

    def __del__(self) -> None:
        sock = getattr(self, "_sock", None)
        if sock is not None:
            try:
                sock.close()
            except OSError:
                pass

    def __repr__(self) -> str:
        return f"<RemoteEnv {self.remote_env_id or '?'} at {self.address}>"
