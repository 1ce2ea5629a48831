"""``icarus serve-env``: serve a gymnasium environment over TCP for RemoteEnv clients (issue #7)."""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
from pathlib import Path
from typing import Any

from icarus_common.errors import UserError

DESCRIPTION = """\
Serve an environment over TCP so that a learner in another process, or on another host, uses it
through pharos_remote.RemoteEnv (gym id pharos-remote-v0). Each connection gets its own
environment instance; several clients may connect at once. The server binds to loopback
(127.0.0.1) unless --host says otherwise, and stops cleanly on SIGTERM or Ctrl-C.

CONFIG_OR_ENV_ID is a registered gymnasium id (pharos-accel-v0, CartPole-v1, or module:Id-v0)
or a YAML experiment config, whose env section (id and config) is served. Once listening, one
line 'serving ID on HOST:PORT ...' is printed on stdout; logs go to stderr. The protocol is
documented in docs/remote_protocol.md."""

EPILOG = """\
examples:
  icarus serve-env pharos-accel-v0
  icarus serve-env pharos-multilane-v0 --env-config '{"lanes_count": 2}' --port 6000
  icarus serve-env configs/accel.yaml --host 0.0.0.0 --token-file ~/.icarus-token
  icarus serve-env CartPole-v1 --port 0          # any free port (printed)

client side (python):
  env = gym.make("pharos-remote-v0", address="simhost:5780", env_id="pharos-accel-v0")"""


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    from pharos_remote.protocol import DEFAULT_PORT

    parser = subparsers.add_parser(
        "serve-env",
        help="serve an environment over TCP for RemoteEnv clients",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("target", metavar="CONFIG_OR_ENV_ID", help="gymnasium env id or YAML experiment config")
    parser.add_argument(
        "--env-config",
        metavar="JSON",
        help="JSON object passed as gym.make(id, config=...) (layered over the YAML's env.config)",
    )
    parser.add_argument("--host", default="127.0.0.1", help="address to bind (default: %(default)s, loopback only)")
    parser.add_argument(
        "--port", type=int, default=DEFAULT_PORT, help="TCP port (default: %(default)s; 0 picks a free port)"
    )
    parser.add_argument("--token-file", metavar="F", help="file holding a shared token that clients must present")
    parser.add_argument(
        "--max-connections", type=int, default=16, metavar="N", help="simultaneous clients (default: %(default)s)"
    )
    parser.add_argument(
        "--idle-timeout",
        type=float,
        default=300.0,
        metavar="S",
        help="close a connection that sends no complete request for S seconds (default: %(default)s)",
    )
    parser.add_argument(
        "--request-timeout",
        type=float,
        default=60.0,
        metavar="S",
        help="close a connection whose reset, step or render runs longer than S seconds (default: %(default)s)",
    )
    parser.add_argument(
        "--handshake-timeout",
        type=float,
        default=10.0,
        metavar="S",
        help="close a connection whose hello (token included) is not complete S seconds after it connects "
        "(default: %(default)s)",
    )
    parser.add_argument(
        "--max-handshakes",
        type=int,
        default=8,
        metavar="N",
        help="connections still in the handshake, apart from the --max-connections slots; when full, the oldest "
        "is dropped (default: %(default)s)",
    )
    parser.add_argument(
        "--fixed-config",
        action="store_true",
        help="refuse clients that ask for their own env config (in hello or in reset options)",
    )
    parser.add_argument(
        "--log-level",
        default="INFO",
        choices=["DEBUG", "INFO", "WARNING", "ERROR"],
        help="stderr log level (default: %(default)s)",
    )
    parser.set_defaults(func=run)
    return parser


def _parse_env_config(text: str | None) -> dict[str, Any]:
    if text is None:
        return {}
    try:
        value = json.loads(text)
    except json.JSONDecodeError as error:
        raise UserError(
            f"--env-config: not valid JSON: {error.msg} (line {error.lineno} column {error.colno})"
        ) from None
    except RecursionError:
        raise UserError("--env-config: not valid JSON: nested too deeply") from None
    except ValueError:  # Python's 4300-digit limit on integers (not a JSONDecodeError)
        raise UserError("--env-config: not valid JSON: an integer of more than 4300 digits") from None
    if not isinstance(value, dict):
        raise UserError(f"--env-config: must be a JSON object, got {type(value).__name__}")
    return value


def _looks_like_config_path(target: str) -> bool:
    return target.endswith((".yaml", ".yml")) or os.sep in target or Path(target).is_file()


def resolve_target(target: str, env_config: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """(env id, env config) for CONFIG_OR_ENV_ID plus the --env-config overrides."""
    if not _looks_like_config_path(target):
        return target, dict(env_config)
    path = Path(target).expanduser()
    if not path.is_file():
        raise UserError(f"{target}: no such config file")
    try:
        from lab.run.experiment import load_experiment_config
    except ImportError as error:
        raise UserError(
            f"{target}: serving a YAML experiment config needs lab.run.experiment, "
            f"which cannot be imported ({error}); pass an env id and --env-config instead"
        ) from None
    experiment = load_experiment_config(path)
    config = dict(experiment.env.config or {})
    config.update(env_config)
    return str(experiment.env.id), config


def _read_token(path_text: str | None) -> str | None:
    if path_text is None:
        return None
    path = Path(path_text).expanduser()
    try:
        token = path.read_text(encoding="utf-8").strip()
    except FileNotFoundError:
        raise UserError(f"--token-file: {path_text}: no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise UserError(f"--token-file: {path_text}: cannot read: {error}") from None
    if not token:
        raise UserError(f"--token-file: {path_text}: the file is empty")
    return token


def _check_limits(args: argparse.Namespace) -> None:
    """One-line ``UserError`` for a port, count or timeout out of range."""
    if not 0 <= args.port < 65536:
        raise UserError(f"--port: {args.port} is not in 0..65535")
    if args.max_connections < 1:
        raise UserError(f"--max-connections: must be at least 1, got {args.max_connections}")
    if not 0 < args.idle_timeout < float("inf"):
        raise UserError(f"--idle-timeout: must be positive and finite, got {args.idle_timeout}")
    if not 0 < args.request_timeout < float("inf"):
        raise UserError(f"--request-timeout: must be positive and finite, got {args.request_timeout}")
    if not 0 < args.handshake_timeout < float("inf"):
        raise UserError(f"--handshake-timeout: must be positive and finite, got {args.handshake_timeout}")
    if args.max_handshakes < 1:
        raise UserError(f"--max-handshakes: must be at least 1, got {args.max_handshakes}")


def run(args: argparse.Namespace) -> int:
    logging.basicConfig(
        level=getattr(logging, args.log_level),
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
        stream=sys.stderr,
    )
    _check_limits(args)
    env_config = _parse_env_config(args.env_config)
    token = _read_token(args.token_file)
    env_id, config = resolve_target(args.target, env_config)

    import gymnasium as gym

    try:
        import envs  # noqa: F401 - registers the Pharos/R environments
    except Exception as error:
        logging.getLogger(__name__).warning("import envs failed (%s: %s)", type(error).__name__, error)

    from pharos_remote.protocol import PROTOCOL_VERSION, format_address
    from pharos_remote.server import EnvServer, serve

    server = EnvServer(
        env_id,
        config,
        host=args.host,
        port=args.port,
        token=token,
        max_connections=args.max_connections,
        idle_timeout=args.idle_timeout,
        request_timeout=args.request_timeout,
        allow_client_config=not args.fixed_config,
        handshake_timeout=args.handshake_timeout,
        max_handshakes=args.max_handshakes,
    )

    def ready(address: tuple[str, int]) -> None:
        print(
            f"serving {env_id} on {format_address(*address)} (protocol {PROTOCOL_VERSION}, pid {os.getpid()})",
            flush=True,
        )

    try:
        server.start()  # makes the env once: a bad id or config fails here, before listening
    except gym.error.Error as error:
        raise UserError(f"cannot make {env_id!r}: {error}") from None
    except OSError as error:
        raise UserError(f"cannot listen on {format_address(args.host, args.port)}: {error.strerror or error}") from None
    except Exception as error:
        raise UserError(f"cannot serve {env_id!r}: {type(error).__name__}: {error}") from None
    serve(server, ready=ready)
    busy = server.running_threads()
    if busy:
        _exit_now(0, len(busy))
    return 0


def _exit_now(code: int, busy: int) -> None:
    """Exit without finalising the interpreter: a connection thread stuck in a C call would be
    killed mid-call by the finalisation (``pthread_exit``), which aborts the process ("FATAL:
    exception not rethrown", exit -6) when the call's stack has C++ frames. The log is flushed first."""
    logging.getLogger(__name__).info("exiting with %d connection thread(s) still busy", busy)
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
