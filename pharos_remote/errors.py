"""Exceptions a :class:`~pharos_remote.client.RemoteEnv` raises, one per error code of the protocol.

Every exception carries ``code`` (the protocol's error code, or a client-side one such as
``"connection_lost"``) and ``fatal``: after a fatal error the connection is closed and the client
must call :meth:`RemoteEnv.reconnect` (which makes a fresh environment on the server, so reset it).
After a non-fatal error the connection and the episode are intact.
"""

from __future__ import annotations

from gymnasium.error import ResetNeeded

__all__ = [
    "AuthenticationError",
    "InvalidActionError",
    "ProtocolError",
    "RemoteConnectionError",
    "RemoteEnvCreationError",
    "RemoteEnvError",
    "RemoteEnvException",
    "ResetNeededError",
    "ServerBusyError",
    "error_for_code",
]


class RemoteEnvError(Exception):
    """Base class: something went wrong talking to a remote environment."""

    def __init__(self, message: str, *, code: str = "error", fatal: bool = False) -> None:
        super().__init__(message)
        self.message = message
        self.code = code
        self.fatal = fatal


class RemoteConnectionError(RemoteEnvError, ConnectionError):
    """No connection: refused, lost, timed out, closed by the server or by :meth:`close`."""


class ServerBusyError(RemoteConnectionError):
    """The server already has its maximum number of connections."""


class AuthenticationError(RemoteEnvError, PermissionError):
    """The server requires a token and the one given was missing or wrong."""


class ProtocolError(RemoteEnvError):
    """A malformed or unexpected message, or a protocol version mismatch."""


class RemoteEnvCreationError(RemoteEnvError, ValueError):
    """The server could not make the environment (unknown id, bad config, bad render mode)."""


class ResetNeededError(RemoteEnvError, ResetNeeded):
    """``step`` before the first ``reset``, after the environment raised, or after an episode end
    that the environment refuses to step past (gymnasium's ``ResetNeeded``)."""


class InvalidActionError(RemoteEnvError, ValueError):
    """The action is not in the action space; the episode is unchanged."""


class RemoteEnvException(RemoteEnvError, RuntimeError):
    """The environment raised an exception on the server; ``remote_type`` names its class."""

    def __init__(self, message: str, *, code: str = "env_error", fatal: bool = False, remote_type: str = "") -> None:
        super().__init__(message, code=code, fatal=fatal)
        self.remote_type = remote_type


#: protocol error code -> exception class (see docs/remote_protocol.md)
_CODE_CLASSES: dict[str, type[RemoteEnvError]] = {
    "bad_frame": ProtocolError,
    "frame_too_large": ProtocolError,
    "reply_too_large": ProtocolError,
    "bad_message": ProtocolError,
    "unknown_type": ProtocolError,
    "not_ready": ProtocolError,
    "version_mismatch": ProtocolError,
    "auth_failed": AuthenticationError,
    "server_busy": ServerBusyError,
    "env_id_mismatch": RemoteEnvCreationError,
    "config_refused": RemoteEnvCreationError,
    "bad_render_mode": RemoteEnvCreationError,
    "make_failed": RemoteEnvCreationError,
    "reset_needed": ResetNeededError,
    "invalid_action": InvalidActionError,
    "env_error": RemoteEnvException,
    "timeout": RemoteConnectionError,
    "shutdown": RemoteConnectionError,
}


def error_for_code(code: str, message: str, fatal: bool, remote_type: str = "") -> RemoteEnvError:
    """The exception a client raises for an ``error`` message from the server."""
    cls = _CODE_CLASSES.get(code, RemoteEnvError)
    if cls is RemoteEnvException:
        return RemoteEnvException(message, code=code, fatal=fatal, remote_type=remote_type)
    return cls(message, code=code, fatal=fatal)
