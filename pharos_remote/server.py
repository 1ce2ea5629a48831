"""Serve a gymnasium environment over TCP: one environment instance per connection.

:class:`EnvServer` listens (loopback by default), accepts up to ``max_connections`` clients and
runs each in its own thread with its own ``gym.make(env_id, ...)`` instance. Nothing a client
sends can take the server down: a bad frame, message, token or action gets an ``error`` message
(and, when the stream cannot continue, a closed connection) plus a log line, and the other
connections are untouched. :func:`serve` runs a server in the foreground until SIGTERM/SIGINT.
The protocol is specified in ``docs/remote_protocol.md``.
"""

from __future__ import annotations

import hashlib
import hmac
import itertools
import logging
import selectors
import signal
import socket
import threading
import time
from collections.abc import Callable, Mapping
from typing import Any

import gymnasium as gym

from pharos_remote import codec
from pharos_remote.protocol import (
    DEFAULT_PORT,
    EXPORTED_ATTRIBUTES,
    MAX_REPLY_BYTES,
    MAX_REQUEST_BYTES,
    PROTOCOL_NAME,
    PROTOCOL_VERSION,
    ConnectionClosed,
    FrameReader,
    FrameTooLarge,
    encode_frame,
    format_address,
)

__all__ = ["EnvServer", "serve"]

logger = logging.getLogger(__name__)

#: serialises render/close across connections: renderers (pygame) are not thread-safe
_ENV_LOCK = threading.RLock()

_REQUEST_TYPES = ("close", "ping", "render", "reset", "step")


class _Fatal(Exception):
    """Send an error message, then end the connection."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(message)
        self.code = code
        self.message = message


class _Abandoned(BaseException):
    """Raised inside a connection's thread once the server has abandoned its request (a
    BaseException, so that an env's ``except Exception`` does not swallow it)."""


def _stop_thread(thread: threading.Thread) -> bool:
    """Ask ``thread`` to stop: :class:`_Abandoned` is raised in it at its next Python instruction
    (a C call, e.g. a long ``time.sleep``, finishes first). True if the request was delivered."""
    import ctypes

    if thread.ident is None or not thread.is_alive():
        return False
    delivered = ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(thread.ident), ctypes.py_object(_Abandoned))
    return delivered == 1


def _short(text: str, limit: int = 200) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


#: longest ``message`` of an error reply (an env's exception text may quote a large input)
MAX_ERROR_MESSAGE = 1000


def _digest(token: str) -> bytes:
    return hashlib.sha256(token.encode("utf-8")).digest()


def make_env(env_id: str, config: Mapping[str, Any] | None, render_mode: str | None) -> gym.Env:
    """``gym.make(env_id, [config=config], [render_mode=...])`` (``config`` only when given)."""
    kwargs: dict[str, Any] = {}
    if config:
        kwargs["config"] = dict(config)
    if render_mode is not None:
        kwargs["render_mode"] = render_mode
    # not under _ENV_LOCK: a slow make (a large street) must not hold up other clients; renderers
    # are created by the first render(), which is serialised
    return gym.make(env_id, **kwargs)


def _close_env(env: gym.Env | None) -> None:
    if env is None:
        return
    try:
        with _ENV_LOCK:
            env.close()
    except Exception:
        logger.exception("error closing an environment")


def describe_env(env: gym.Env) -> dict[str, Any]:
    """The env part of the welcome message (raises CodecError for unsupported spaces)."""
    unwrapped = env.unwrapped
    attributes = {}
    for name in EXPORTED_ATTRIBUTES:
        if hasattr(unwrapped, name):
            try:
                attributes[name] = codec.encode_value(getattr(unwrapped, name))
            except codec.CodecError:
                logger.warning("not exporting attribute %s (not encodable)", name)
    metadata = {}
    for key in ("render_modes", "render_fps"):
        if key in env.metadata:
            try:
                metadata[key] = codec.encode_value(env.metadata[key])
            except codec.CodecError:
                pass
    return {
        "observation_space": codec.encode_space(env.observation_space),
        "action_space": codec.encode_space(env.action_space),
        "metadata": metadata,
        "attributes": attributes,
    }


def _check_protocol(hello: Any) -> None:
    """``_Fatal`` unless ``hello`` is a hello of this protocol and version."""
    if not isinstance(hello, dict) or hello.get("type") != "hello":
        got = hello.get("type") if isinstance(hello, dict) else type(hello).__name__
        raise _Fatal("not_ready", f"expected a 'hello' message first, got {got!r}")
    protocol = hello.get("protocol")
    if not isinstance(protocol, str) or protocol != PROTOCOL_NAME:
        raise _Fatal("bad_message", f"hello: protocol must be {PROTOCOL_NAME!r}, got {_short(repr(protocol))}")
    version = hello.get("version")
    if type(version) is not int or version != PROTOCOL_VERSION:
        raise _Fatal(
            "version_mismatch",
            f"client speaks protocol version {_short(repr(version))}, server speaks version {PROTOCOL_VERSION}",
        )


def _check_token(hello: dict, expected_digest: bytes) -> None:
    token = hello.get("token")
    if not isinstance(token, str) or not token:
        raise _Fatal("auth_failed", "authentication failed: this server requires a token")
    try:
        digest = _digest(token)
    except UnicodeEncodeError:  # a lone surrogate: no UTF-8 text can equal the token
        raise _Fatal("auth_failed", "authentication failed: wrong token") from None
    if not hmac.compare_digest(digest, expected_digest):
        raise _Fatal("auth_failed", "authentication failed: wrong token")


def _env_request(hello: dict, server: EnvServer) -> tuple[dict | None, str | None]:
    """``(client config, render mode)`` of ``hello``, checked against what ``server`` serves."""
    env_id = hello.get("env_id")
    if env_id is not None and not isinstance(env_id, str):
        raise _Fatal("bad_message", f"hello: env_id must be a string or null, got {type(env_id).__name__}")
    if env_id is not None and env_id != server.env_id:
        raise _Fatal("env_id_mismatch", f"this server serves {server.env_id!r}, not {_short(repr(env_id))}")
    config = hello.get("config")
    if config is not None and not isinstance(config, dict):
        raise _Fatal("bad_message", f"hello: config must be an object or null, got {type(config).__name__}")
    if config and not server.allow_client_config:
        raise _Fatal("config_refused", "this server does not accept a client config (it runs a fixed config)")
    render_mode = hello.get("render_mode")
    if render_mode is not None and not (isinstance(render_mode, str) and render_mode == "rgb_array"):
        raise _Fatal("bad_render_mode", f"render_mode must be null or 'rgb_array', got {_short(repr(render_mode))}")
    return config, render_mode


class _Connection:
    """One client: its socket, its environment, its thread."""

    def __init__(self, server: EnvServer, sock: socket.socket, peer: str, number: int) -> None:
        self.server = server
        self.sock = sock
        self.peer = peer
        self.name = f"#{number} {peer}"
        self.reader = FrameReader(sock, server.max_request_bytes, frame_timeout=server.idle_timeout)
        self.send_lock = threading.Lock()
        self.env: gym.Env | None = None
        #: when the running env call (reset/step/render) started, for the server's watchdog
        self.busy_since: float | None = None
        self.busy_what = ""
        self.timed_out = False
        self.needs_reset = True
        self.in_episode = False
        self.episode_steps = 0
        self.closed_by_client = False
        self.ended = False
        self.accepted_at = time.monotonic()
        self.thread = threading.Thread(target=self.run, name=f"remote-env-{number}", daemon=True)

    # -- sending

    def send(self, message: dict) -> None:
        frame = encode_frame(message)
        with self.send_lock:
            if self.ended:
                raise ConnectionClosed(partial=False)
            self.sock.sendall(frame)

    def send_error(self, code: str, message: str, fatal: bool = False, remote_type: str | None = None) -> None:
        message = _short(message, MAX_ERROR_MESSAGE)
        reply = {"type": "error", "code": code, "message": message, "fatal": fatal}
        if remote_type:
            reply["remote_type"] = remote_type
        level = logging.INFO if code in ("timeout", "shutdown") else logging.WARNING
        logger.log(level, "%s: %s error: %s%s", self.name, code, message, " (closing)" if fatal else "")
        try:
            self.send(reply)
        except (OSError, ConnectionClosed):
            pass

    def abort(self, code: str, message: str) -> None:
        """From another thread (server shutdown): tell the client, then unblock our thread."""
        self.send_error(code, message, fatal=True)
        self._end()

    def _end(self, *, close: bool = False) -> None:
        """No more sends; shut the socket down (unblocking a read in our thread), and close it."""
        with self.send_lock:
            self.ended = True
            try:
                self.sock.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            if close:
                self.sock.close()

    # -- the connection's life

    def run(self) -> None:
        started = time.monotonic()
        try:
            self._serve()
        except _Abandoned:
            logger.info("%s: the abandoned %s stopped", self.name, self.busy_what or "handshake")
        finally:
            self._finish(started)

    def _serve(self) -> None:
        try:
            self._handshake()
            while not self.closed_by_client:
                try:
                    message = self.reader.read_message()
                except codec.CodecError as error:
                    self.send_error("bad_message", f"malformed message: {error}")
                    continue
                self._dispatch(message)
        except _Fatal as fatal:
            self.send_error(fatal.code, fatal.message, fatal=True)
        except FrameTooLarge as error:
            self.send_error("frame_too_large", str(error), fatal=True)
        except TimeoutError:
            self.send_error(
                "timeout",
                f"no complete request within {self.server.idle_timeout:g} s; closing the connection",
                fatal=True,
            )
        except ConnectionClosed as closed:
            if self.server.stopping:
                pass
            elif closed.partial:
                logger.warning("%s: client disconnected in the middle of a frame", self.name)
        except OSError as error:
            if not self.server.stopping and not self.ended:
                logger.warning("%s: connection error: %s", self.name, error)
        except Exception:
            logger.exception("%s: internal error", self.name)
            self.send_error("internal_error", "internal server error (see the server log)", fatal=True)

    def _finish(self, started: float) -> None:
        if self.in_episode and not self.closed_by_client and not self.server.stopping and not self.timed_out:
            logger.warning("%s: client disconnected mid-episode after %d steps", self.name, self.episode_steps)
        _close_env(self.env)
        self.env = None
        self.server._release(self)
        self._end(close=True)
        logger.info("%s: connection closed after %.1f s", self.name, time.monotonic() - started)

    def _handshake(self) -> None:
        """The hello, within ``handshake_timeout`` of the accept; then a slot (refused when all are
        taken), the env (under the request timeout) and the welcome."""
        server = self.server
        hello = self._read_hello(self.accepted_at + server.handshake_timeout)
        _check_protocol(hello)
        if server._token_digest is not None:
            _check_token(hello, server._token_digest)
        config, render_mode = _env_request(hello, server)
        server._authenticate(self)
        self.sock.settimeout(server.idle_timeout)
        merged = {**server.config, **(config or {})}
        logger.info("%s: making %s", self.name, server.env_id)
        try:
            described = self._env_call("make", lambda: self._make(merged, render_mode))
        except Exception as error:
            logger.warning("%s: cannot make %s", self.name, server.env_id, exc_info=True)
            raise _Fatal("make_failed", f"cannot make {server.env_id!r}: {type(error).__name__}: {error}") from None
        welcome = {
            "type": "welcome",
            "protocol": PROTOCOL_NAME,
            "version": PROTOCOL_VERSION,
            "env_id": server.env_id,
            "render_mode": render_mode,
            "max_request_bytes": server.max_request_bytes,
            "idle_timeout": server.idle_timeout,
            "request_timeout": server.request_timeout,
            **described,
        }
        self.send(welcome)
        logger.info("%s: serving %s%s", self.name, server.env_id, " with a client config" if config else "")

    def _read_hello(self, deadline: float) -> Any:
        try:
            return self.reader.read_message(deadline)
        except codec.CodecError as error:
            raise _Fatal("bad_message", f"malformed message: {error}") from None
        except TimeoutError:
            raise _Fatal(
                "timeout",
                f"no hello within the server's handshake timeout of {self.server.handshake_timeout:g} s; "
                "closing the connection",
            ) from None

    def _make(self, config: dict[str, Any], render_mode: str | None) -> dict[str, Any]:
        self.env = make_env(self.server.env_id, config, render_mode)
        return describe_env(self.env)

    def _dispatch(self, message: Any) -> None:
        if not isinstance(message, dict) or not isinstance(message.get("type"), str):
            self.send_error("bad_message", "a message must be a JSON object with a string 'type'")
            return
        kind = message["type"]
        if kind == "step":
            self._step(message)
        elif kind == "reset":
            self._reset(message)
        elif kind == "render":
            self._render()
        elif kind == "close":
            _close_env(self.env)
            self.env = None
            self.closed_by_client = True
            self.send({"type": "closed"})
        elif kind == "ping":
            self.send({"type": "pong"})
        else:
            self.send_error(
                "unknown_type",
                f"unknown message type {_short(kind, 60)!r}; expected one of: {', '.join(_REQUEST_TYPES)}",
            )

    def _send_reply(self, reply: dict, what: str) -> bool:
        """Send ``reply`` unless its frame would exceed the client's limit (``MAX_REPLY_BYTES``):
        then a non-fatal ``reply_too_large`` error (after a reset or step, a reset is needed)."""
        frame = encode_frame(reply)
        size = len(frame) - 4
        if size > MAX_REPLY_BYTES:
            if what != "render":
                self.needs_reset = True
                self.in_episode = False
            hint = " (a smaller screen_width / screen_height gives smaller frames)" if what == "render" else ""
            self.send_error(
                "reply_too_large",
                f"{what}: the reply of {size} bytes exceeds the client's limit of {MAX_REPLY_BYTES} bytes{hint}",
            )
            return False
        with self.send_lock:
            if self.ended:
                raise ConnectionClosed(partial=False)
            self.sock.sendall(frame)
        return True

    def _env_call(self, what: str, function: Callable[[], Any]) -> Any:
        """``function()``, marked busy so that the server's watchdog can time it out.

        A call that overruns ``request_timeout`` is abandoned by the watchdog
        (:meth:`EnvServer._watch`), which tells the client, closes the connection, frees its slot
        and stops this thread (:func:`_stop_thread`: at the call's next Python instruction; a
        thread stuck in one C call, a daemon, finishes when that call returns).
        """
        self.busy_what = what
        self.busy_since = time.monotonic()
        try:
            return function()
        finally:
            self.busy_since = None

    def time_out(self) -> None:
        """From the watchdog thread: the running env call overran the request timeout."""
        self.timed_out = True
        timeout = self.server.request_timeout
        logger.warning("%s: %s still running after %g s; abandoning it and its env", self.name, self.busy_what, timeout)
        self.abort("timeout", f"{self.busy_what} did not return within the server's request timeout of {timeout:g} s")
        _stop_thread(self.thread)

    def _env_failed(self, what: str, error: Exception) -> None:
        self.needs_reset = True
        self.in_episode = False
        logger.warning("%s: the environment raised in %s", self.name, what, exc_info=True)
        self.send_error("env_error", f"{what}: {type(error).__name__}: {error}", remote_type=type(error).__name__)

    def _reset(self, message: dict) -> None:
        seed = message.get("seed")
        if seed is not None and type(seed) is not int:
            self.send_error("bad_message", f"reset: seed must be an integer or null, got {_short(repr(seed))}")
            return
        options = message.get("options")
        if options is not None and not isinstance(options, dict):
            self.send_error("bad_message", f"reset: options must be an object or null, got {type(options).__name__}")
            return
        if options is not None and "config" in options and not self.server.allow_client_config:
            # highway-env's (and Pharos/R's) reset(options={"config": ...}) reconfigures the env:
            # under --fixed-config that is refused like a config in hello; the episode is unchanged
            self.send_error(
                "config_refused",
                "reset: options.config refused: this server does not accept a client config (it runs a fixed config)",
            )
            return
        try:
            obs, info = self._env_call("reset", lambda: self.env.reset(seed=seed, options=options))
            reply = {"type": "reset_result", "obs": codec.encode_value(obs), "info": codec.encode_value(info)}
        except Exception as error:
            self._env_failed("reset", error)
            return
        if not self._send_reply(reply, "reset"):
            return
        self.needs_reset = False
        self.in_episode = True
        self.episode_steps = 0

    def _step(self, message: dict) -> None:
        if self.needs_reset:
            self.send_error("reset_needed", "step before reset: call reset() first")
            return
        if "action" not in message:
            self.send_error("bad_message", "step: missing 'action'")
            return
        action = message["action"]
        space = self.env.action_space
        try:
            valid = bool(space.contains(action))
        except Exception:
            valid = False
        if not valid:
            self.send_error("invalid_action", f"action {_short(repr(action))} is not in the action space {space}")
            return
        try:
            obs, reward, terminated, truncated, info = self._env_call("step", lambda: self.env.step(action))
            reply = {
                "type": "step_result",
                "obs": codec.encode_value(obs),
                "reward": codec.encode_value(reward),
                "terminated": codec.encode_value(terminated),
                "truncated": codec.encode_value(truncated),
                "info": codec.encode_value(info),
            }
        except gym.error.ResetNeeded as error:  # the env's episode is over (a Pharos/R lap that ended)
            self.needs_reset = True
            self.in_episode = False
            self.send_error("reset_needed", f"step: {error}")
            return
        except Exception as error:
            self._env_failed("step", error)
            return
        if not self._send_reply(reply, "step"):
            return
        self.episode_steps += 1
        self.in_episode = not (terminated or truncated)

    def _locked_render(self) -> Any:
        with _ENV_LOCK:
            return self.env.render()

    def _render(self) -> None:
        try:
            frame = self._env_call("render", self._locked_render)
            encoded = codec.encode_value(frame, binary=True)
        except Exception as error:
            logger.warning("%s: the environment raised in render", self.name, exc_info=True)
            self.send_error("env_error", f"render: {type(error).__name__}: {error}", remote_type=type(error).__name__)
            return
        self._send_reply({"type": "render_result", "frame": encoded}, "render")


class EnvServer:
    """A TCP server of ``env_id`` (made with ``config``, which clients may extend).

    ``start()`` binds and listens (``port=0`` picks a free port; see :attr:`address`),
    ``serve_forever()`` accepts until ``request_shutdown()`` / ``shutdown()``, then closes the
    listening socket, tells connected clients and joins their threads. Also a context manager that
    serves in a background thread.
    """

    def __init__(
        self,
        env_id: str,
        config: Mapping[str, Any] | None = None,
        *,
        host: str = "127.0.0.1",
        port: int = DEFAULT_PORT,
        token: str | None = None,
        max_connections: int = 16,
        idle_timeout: float = 300.0,
        request_timeout: float = 60.0,
        max_request_bytes: int = MAX_REQUEST_BYTES,
        allow_client_config: bool = True,
        handshake_timeout: float = 10.0,
        max_handshakes: int = 8,
    ) -> None:
        if max_connections < 1:
            raise ValueError(f"max_connections must be at least 1, got {max_connections}")
        if not 0 < idle_timeout < float("inf"):
            raise ValueError(f"idle_timeout must be positive and finite, got {idle_timeout}")
        if not 0 < request_timeout < float("inf"):
            raise ValueError(f"request_timeout must be positive and finite, got {request_timeout}")
        if not 0 < max_request_bytes <= MAX_REPLY_BYTES:
            raise ValueError(f"max_request_bytes must be in 1..{MAX_REPLY_BYTES}, got {max_request_bytes}")
        if token is not None and not token:
            raise ValueError("token must be a non-empty string or None")
        if not 0 < handshake_timeout < float("inf"):
            raise ValueError(f"handshake_timeout must be positive and finite, got {handshake_timeout}")
        if max_handshakes < 1:
            raise ValueError(f"max_handshakes must be at least 1, got {max_handshakes}")
        self.env_id = env_id
        self.config: dict[str, Any] = dict(config or {})
        self.host = host
        self.port = port
        self.max_connections = max_connections
        self.idle_timeout = float(idle_timeout)
        self.request_timeout = float(request_timeout)
        self.max_request_bytes = max_request_bytes
        self.allow_client_config = allow_client_config
        self._token_digest = _digest(token) if token else None
        self._listener: socket.socket | None = None
        self.handshake_timeout = float(handshake_timeout)
        self.max_handshakes = max_handshakes
        #: authenticated connections (they hold the ``max_connections`` slots)
        self._connections: set[_Connection] = set()
        #: connections still in the handshake, oldest first (a separate pool of ``max_handshakes``)
        self._handshaking: dict[_Connection, None] = {}
        #: connections whose request was abandoned, while their thread runs
        self._abandoned: set[_Connection] = set()
        #: every connection thread started and maybe still alive
        self._threads: set[threading.Thread] = set()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._done = threading.Event()
        self._counter = itertools.count(1)
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_w.setblocking(False)
        self._thread: threading.Thread | None = None
        self.stopping = False

    @property
    def address(self) -> tuple[str, int]:
        """``(host, port)`` actually bound (after :meth:`start`)."""
        if self._listener is None:
            raise RuntimeError("the server is not started")
        name = self._listener.getsockname()
        return name[0], name[1]

    def check(self) -> None:
        """Make the env once (without a client config) to fail early on a bad id, config or space."""
        env = make_env(self.env_id, self.config, None)
        try:
            describe_env(env)
        finally:
            _close_env(env)

    def start(self) -> tuple[str, int]:
        """Check the env, bind and listen; returns the bound address."""
        self.check()
        family, kind, proto, _, sockaddr = socket.getaddrinfo(
            self.host, self.port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE
        )[0]
        listener = socket.socket(family, kind, proto)
        try:
            listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            listener.bind(sockaddr)
            # a backlog beyond the pools: a burst of connections waits for accept, not for SYN retries
            listener.listen(min(max(64, 2 * (self.max_connections + self.max_handshakes)), socket.SOMAXCONN))
        except OSError:
            listener.close()
            raise
        listener.setblocking(False)
        self._listener = listener
        host, port = self.address
        logger.info(
            "serving %s on %s (protocol %d, max %d connections, idle timeout %g s, request timeout %g s, %s%s)",
            self.env_id, format_address(host, port), PROTOCOL_VERSION, self.max_connections,
            self.idle_timeout, self.request_timeout, "token required" if self._token_digest else "no token",
            "" if self.allow_client_config else ", fixed config",
        )  # fmt: skip
        if self._token_digest is None and not _is_loopback(host):
            logger.warning("listening on %s without a token: anyone who can reach this port can use it", host)
        return host, port

    def serve_forever(self) -> None:
        """Accept connections until a shutdown is requested, then clean up (see :meth:`shutdown`)."""
        if self._listener is None:
            self.start()
        selector = selectors.DefaultSelector()
        selector.register(self._listener, selectors.EVENT_READ)
        selector.register(self._wake_r, selectors.EVENT_READ)
        try:
            tick = min(1.0, self.request_timeout / 10)
            while not self._stop.is_set():
                for key, _ in selector.select(timeout=tick):
                    if key.fileobj is self._listener and not self._stop.is_set():
                        self._accept()
                self._watch()
        finally:
            selector.close()
            self._cleanup()

    def _accept(self) -> None:
        """Accept a connection into the handshake pool; when the pool is full, its oldest
        connection is dropped, so that sockets that never authenticate cannot lock clients out."""
        try:
            sock, peer = self._listener.accept()
        except (BlockingIOError, InterruptedError):
            return
        except OSError as error:  # e.g. EMFILE: keep serving the others
            logger.warning("accept failed: %s", error)
            time.sleep(0.05)
            return
        sock.setblocking(True)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        sock.settimeout(self.handshake_timeout)
        connection = _Connection(self, sock, format_address(peer[0], peer[1]), next(self._counter))
        with self._lock:
            oldest = next(iter(self._handshaking)) if len(self._handshaking) >= self.max_handshakes else None
            if oldest is not None:
                del self._handshaking[oldest]
            self._handshaking[connection] = None
        if oldest is not None:
            logger.warning("%s: dropped: %d connections in the handshake (the limit)", oldest.name, self.max_handshakes)
            oldest.abort("server_busy", f"server busy: {self.max_handshakes} connections in the handshake (the limit)")
        logger.info("%s: connected", connection.name)
        with self._lock:
            self._threads = {thread for thread in self._threads if thread.is_alive()}
            self._threads.add(connection.thread)
        connection.thread.start()

    def _authenticate(self, connection: _Connection) -> None:
        """Move ``connection`` from the handshake pool to a slot (``_Fatal`` when every slot is taken)."""
        with self._lock:
            self._handshaking.pop(connection, None)
            busy = len(self._connections) >= self.max_connections
            if not busy:
                self._connections.add(connection)
        if busy:
            limit = self.max_connections
            logger.warning("refusing %s: %d connections already open (the limit)", connection.peer, limit)
            raise _Fatal("server_busy", f"server busy: {self.max_connections} connections already open (the limit)")

    def _watch(self) -> None:
        """Time out env calls running longer than ``request_timeout``: the client gets a fatal
        ``timeout`` error and the connection's slot is freed at once (its thread is abandoned)."""
        now = time.monotonic()
        with self._lock:
            overdue = [
                c
                for c in self._connections
                if c.busy_since is not None and now - c.busy_since > self.request_timeout and not c.timed_out
            ]
            for connection in overdue:
                self._connections.discard(connection)
                self._abandoned.add(connection)
        for connection in overdue:
            connection.time_out()

    def _release(self, connection: _Connection) -> None:
        with self._lock:
            self._connections.discard(connection)
            self._handshaking.pop(connection, None)
            self._abandoned.discard(connection)

    def running_threads(self) -> list[threading.Thread]:
        """The connection threads still alive (abandoned ones and ones finishing included)."""
        with self._lock:
            self._threads = {thread for thread in self._threads if thread.is_alive()}
            return list(self._threads)

    def request_shutdown(self) -> None:
        """Ask :meth:`serve_forever` to stop (safe to call from a signal handler)."""
        self._stop.set()
        try:
            self._wake_w.send(b"x")
        except OSError:
            pass

    def _cleanup(self, join_timeout: float = 5.0) -> None:
        """Close the listener, tell every client, stop every connection thread (abandoned ones too)
        and wait up to ``join_timeout`` s for them."""
        self.stopping = True
        if self._listener is not None:
            self._listener.close()
        with self._lock:
            connections = [*self._connections, *self._handshaking]
            abandoned = list(self._abandoned)
        if connections:
            logger.info("shutting down: closing %d connection(s)", len(connections))
        for connection in connections:
            connection.abort("shutdown", "server shutting down")
        for connection in (*connections, *abandoned):
            if connection.busy_since is not None:
                _stop_thread(connection.thread)
        deadline = time.monotonic() + join_timeout
        for connection in (*connections, *abandoned):
            connection.thread.join(max(0.0, deadline - time.monotonic()))
            if connection.thread.is_alive():
                logger.warning("%s: thread still busy at shutdown (abandoned)", connection.name)
        self._wake_r.close()
        self._wake_w.close()
        logger.info("server stopped")
        self._done.set()

    def shutdown(self, timeout: float = 10.0) -> None:
        """Stop serving and wait (up to ``timeout`` s) for the cleanup to finish."""
        self.request_shutdown()
        if self._thread is not None:
            self._thread.join(timeout)
        elif self._listener is not None and not self._done.is_set():
            self._done.wait(timeout)

    def serve_in_background(self) -> tuple[str, int]:
        """``start()`` then ``serve_forever()`` in a daemon thread; returns the bound address."""
        address = self.start()
        self._thread = threading.Thread(target=self.serve_forever, name="remote-env-server", daemon=True)
        self._thread.start()
        return address

    def __enter__(self) -> EnvServer:
        self.serve_in_background()
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.shutdown()


def _is_loopback(host: str) -> bool:
    import ipaddress

    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return host == "localhost"


def serve(server: EnvServer, ready: Callable[[tuple[str, int]], None] | None = None) -> None:
    """Run ``server`` in the foreground until SIGTERM or SIGINT, then shut it down cleanly.

    ``ready(address)`` is called once the server listens (the CLI prints the bound port).
    Must be called from the main thread (it installs signal handlers, restored afterwards).
    """
    address = server.address if server._listener is not None else server.start()

    received: list[int] = []

    def on_signal(signum: int, frame: object) -> None:
        received.append(signum)  # no logging here: the handler may interrupt a log call
        server.request_shutdown()

    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        if ready is not None:
            ready(address)
        server.serve_forever()
        if received:
            logger.info("stopped by %s", signal.Signals(received[0]).name)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
