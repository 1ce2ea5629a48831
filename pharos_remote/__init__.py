"""Gymnasium environments over TCP (issue #7): ``icarus serve-env`` and :class:`RemoteEnv`.

The server (:class:`EnvServer`, :func:`serve`) makes one environment per connection; the client
(:class:`RemoteEnv`, registered as ``pharos-remote-v0``) behaves as the local environment would.
The wire protocol (length-prefixed strict JSON frames, versioned handshake, optional token) is
specified in ``docs/remote_protocol.md``.
"""

from pharos_remote.client import RemoteEnv
from pharos_remote.errors import (
    AuthenticationError,
    InvalidActionError,
    ProtocolError,
    RemoteConnectionError,
    RemoteEnvCreationError,
    RemoteEnvError,
    RemoteEnvException,
    ResetNeededError,
    ServerBusyError,
)
from pharos_remote.protocol import DEFAULT_PORT, MAX_REPLY_BYTES, MAX_REQUEST_BYTES, PROTOCOL_VERSION
from pharos_remote.server import EnvServer, serve

__all__ = [
    "DEFAULT_PORT",
    "MAX_REPLY_BYTES",
    "MAX_REQUEST_BYTES",
    "PROTOCOL_VERSION",
    "AuthenticationError",
    "EnvServer",
    "InvalidActionError",
    "ProtocolError",
    "RemoteConnectionError",
    "RemoteEnv",
    "RemoteEnvCreationError",
    "RemoteEnvError",
    "RemoteEnvException",
    "ResetNeededError",
    "ServerBusyError",
    "serve",
]
