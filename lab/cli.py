"""The ``icarus`` command line: one subcommand per module in :mod:`lab.commands`.

Each command module exposes ``add_parser(subparsers)`` (which sets ``func`` on its parser) and
is imported lazily by name, so ``icarus --help`` stays fast and a command's heavy imports
(torch, matplotlib) are paid only when it runs.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import os
import sys
from collections.abc import Sequence

from icarus_common.errors import UserError

#: subcommand name -> module in lab.commands that defines it
COMMANDS: dict[str, str] = {
    "train": "train",
    "evaluate": "evaluate",
    "plot": "plot",
    "reproduce": "reproduce",
    "compare": "compare",
    "tune": "tune",
    "serve-env": "serve_env",
    "configs": "configs",
    "doctor": "doctor",
}

#: argument names that take a config file: a shipped config's name works there from any folder
CONFIG_ARGUMENTS = ("config", "ablation")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="icarus",
        description=(
            "Icarus: tabular Q-learning with prioritized sweeping (Dyna) driving Pharos/R, "
            "a highway-env rebuild of the paper's traffic simulator."
        ),
        epilog="Run 'icarus COMMAND --help' for a command's options and examples.",
    )
    from icarus import __version__

    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    subparsers = parser.add_subparsers(title="commands", metavar="COMMAND")
    for module_name in COMMANDS.values():
        module = importlib.import_module(f"lab.commands.{module_name}")
        module.add_parser(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "func"):
        parser.print_help()
        return 0
    from lab.commands.doctor import warn_if_foreign
    from lab.measure.headless import quiet_headless_rendering

    warn_if_foreign()
    quiet_headless_rendering()  # before any command draws a frame (evaluate --video, serve-env)
    _use_shipped_configs(args)
    try:
        return int(args.func(args) or 0)
    except UserError as error:
        print(f"icarus: error: {_bounded(str(error))}", file=sys.stderr)
        return 2
    except OSError as error:
        if error.errno not in _FILE_SYSTEM_ERRORS:
            raise
        print(f"icarus: error: {_describe(error)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("icarus: interrupted", file=sys.stderr)
        return 130


def _use_shipped_configs(args: argparse.Namespace) -> None:
    """A config argument that is no file here but names a shipped config (``icarus train accel``) becomes that file."""
    from lab.run.shipped import find_shipped

    for name in CONFIG_ARGUMENTS:
        value = getattr(args, name, None)
        if value is None or os.path.lexists(value):  # lexists: False, not an error, for an over-long name
            continue
        shipped = find_shipped(value)
        if shipped is not None:
            print(f"icarus: {value}: using the shipped config {shipped}", file=sys.stderr)
            setattr(args, name, shipped)


#: errno values that are the user's to fix (permissions, a read-only or full file system, a size limit)
_FILE_SYSTEM_ERRORS = frozenset(
    {errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOSPC, errno.EFBIG, errno.EDQUOT, errno.ENOTDIR, errno.EISDIR}
)


def _describe(error: OSError) -> str:
    """``cannot write PATH: Permission denied`` (the writers name their file; SB3's Monitor does not)."""
    if error.filename is None:
        return f"a file could not be written: {error.strerror} (a full disk, or a file-size limit?)"
    return f"cannot write {error.filename}: {error.strerror}"


#: longest error message printed (messages quote user input, cut shorter where they do; this is the last guard)
MAX_ERROR_CHARS = 2000


def _bounded(text: str) -> str:
    return text if len(text) <= MAX_ERROR_CHARS else text[: MAX_ERROR_CHARS - 3] + "..."


if __name__ == "__main__":
    sys.exit(main())
