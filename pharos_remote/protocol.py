"""The wire format of the remote-environment protocol: constants, frames and addresses.

A frame is a 4-byte big-endian unsigned payload length followed by that many bytes of UTF-8
strict JSON, one JSON object (a *message*) per frame, ``"type"`` naming the message. The full
specification (messages, error codes, limits) is ``docs/remote_protocol.md``.
"""

from __future__ import annotations

import socket
import struct
import time
from typing import Any

from pharos_remote import codec

__all__ = [
    "DEFAULT_PORT",
    "EXPORTED_ATTRIBUTES",
    "HEADER",
    "MAX_REPLY_BYTES",
    "MAX_REQUEST_BYTES",
    "PROTOCOL_NAME",
    "PROTOCOL_VERSION",
    "ConnectionClosed",
    "FrameReader",
    "FrameTimeout",
    "FrameTooLarge",
    "format_address",
    "parse_address",
    "send_message",
]

PROTOCOL_NAME = "icarus-remote-env"
#: bumped on any incompatible change; client and server must speak the same version
PROTOCOL_VERSION = 1
#: the port ``icarus serve-env`` listens on unless told otherwise
DEFAULT_PORT = 5780
#: largest frame payload the server accepts from a client (requests are small)
MAX_REQUEST_BYTES = 1 << 20
#: largest frame payload a client accepts from a server (render frames can be large)
MAX_REPLY_BYTES = 64 << 20

#: attributes of the unwrapped env sent in the welcome (when present and encodable) and set on
#: the client, so that ``RemoteEnv.unwrapped.percept_names`` works like the local env's, and the
#: task facts that measuring code reads (settling distance, lap completion, plots) are there too
EXPORTED_ATTRIBUTES = (
    "percept_names",
    "speed_limit_ftps",
    "segment_length_ft",
    "max_lap_time_s",
    "decision_interval_s",
    "accelerations_ftps2",
    # the task facts Icarus picks its default bins from (icarus.default_bins.TASK_FACTS), so Icarus
    # trains on a remote Pharos/R env with no discretizer in its config
    "road_kind",
    "sensor_range_ft",
    "lanes_count",
    "lane_changes",
    "fine_gap_bins",
    "sensed_percepts",
    "none_reading",
)

HEADER = struct.Struct(">I")
_RECV_CHUNK = 1 << 16
_RECV_MAX = 1 << 22


class ConnectionClosed(Exception):
    """The peer closed the connection; ``partial`` when it did so in the middle of a frame."""

    def __init__(self, partial: bool) -> None:
        super().__init__("connection closed in the middle of a frame" if partial else "connection closed")
        self.partial = partial


class FrameTooLarge(Exception):
    """A frame header announced more bytes than the limit (the payload is not read)."""

    def __init__(self, size: int, limit: int) -> None:
        super().__init__(f"frame of {size} bytes exceeds the limit of {limit} bytes")
        self.size = size
        self.limit = limit


class FrameTimeout(TimeoutError):
    """A frame started but did not complete within the frame deadline."""


def encode_frame(message: dict) -> bytes:
    payload = codec.dumps(message)
    return HEADER.pack(len(payload)) + payload


def send_message(sock: socket.socket, message: dict) -> None:
    """Send one message as one frame with one ``sendall`` (header and payload together)."""
    sock.sendall(encode_frame(message))


class FrameReader:
    """Reads whole frames from a socket through a buffer (usually one ``recv`` per frame).

    The socket's own timeout bounds each wait for data (raising :class:`TimeoutError`); once a
    frame has started, ``frame_timeout`` seconds bound the whole frame, so a peer that trickles
    bytes cannot hold a connection forever.
    """

    def __init__(self, sock: socket.socket, max_bytes: int, frame_timeout: float | None = None) -> None:
        self.sock = sock
        self.max_bytes = max_bytes
        self.frame_timeout = frame_timeout
        self._buf = bytearray()
        self._deadline: float | None = None
        self._fixed_deadline = False

    def pending(self) -> bool:
        """True if bytes of a next frame are already buffered."""
        return bool(self._buf)

    def _fill(self, needed: int) -> None:
        if self._deadline is not None:
            left = self._deadline - time.monotonic()
            if left <= 0:
                raise FrameTimeout(f"frame not completed within {self.frame_timeout:g} s")
            if self._fixed_deadline:
                self.sock.settimeout(left)
        chunk = self.sock.recv(min(max(needed, _RECV_CHUNK), _RECV_MAX))
        if not chunk:
            raise ConnectionClosed(partial=bool(self._buf))
        if self._deadline is None and self.frame_timeout is not None:
            self._deadline = time.monotonic() + self.frame_timeout
        self._buf += chunk

    def read_payload(self, deadline: float | None = None) -> bytes:
        """The next frame's payload (bytes); raises ConnectionClosed, FrameTooLarge, TimeoutError.

        ``deadline`` (a ``time.monotonic()`` value) bounds the whole frame, from now, whether or
        not it has started (the server's handshake); the socket's timeout is then set to what is left.
        """
        buf = self._buf
        self._deadline = deadline
        self._fixed_deadline = deadline is not None
        if deadline is None and buf and self.frame_timeout is not None:
            self._deadline = time.monotonic() + self.frame_timeout
        while len(buf) < 4:
            self._fill(4 - len(buf))
        (size,) = HEADER.unpack_from(buf)
        if size > self.max_bytes:
            raise FrameTooLarge(size, self.max_bytes)
        end = 4 + size
        while len(buf) < end:
            self._fill(end - len(buf))
        payload = bytes(buf[4:end])
        del buf[:end]
        self._deadline, self._fixed_deadline = None, False
        return payload

    def read_message(self, deadline: float | None = None) -> Any:
        """The next frame decoded (raises :class:`codec.CodecError` for bad JSON); ``deadline`` as in
        :meth:`read_payload`."""
        return codec.loads(self.read_payload(deadline))


def parse_address(address: Any) -> tuple[str, int]:
    """``"host:port"``, ``"[v6]:port"`` or ``(host, port)`` -> ``(host, port)``; ValueError otherwise."""
    host: Any
    port: Any
    if isinstance(address, str):
        text = address.strip()
        host, sep, port = text.rpartition(":")
        if not sep or not host:
            raise ValueError(f"address must be 'host:port' or (host, port), got {address!r}")
        if host.startswith("[") and host.endswith("]"):
            host = host[1:-1]
        try:
            port = int(port)
        except ValueError:
            raise ValueError(f"address {address!r}: port {port!r} is not an integer") from None
    elif isinstance(address, (tuple, list)) and len(address) == 2:
        host, port = address
        if not isinstance(host, str) or not host or isinstance(port, bool) or not isinstance(port, int):
            raise ValueError(f"address must be 'host:port' or (host, port), got {address!r}")
    else:
        raise ValueError(f"address must be 'host:port' or (host, port), got {address!r}")
    if not 0 < port < 65536:
        raise ValueError(f"address {address!r}: port {port} is not in 1..65535")
    return host, port


def format_address(host: str, port: int) -> str:
    return f"[{host}]:{port}" if ":" in host else f"{host}:{port}"
