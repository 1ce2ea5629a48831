"""``icarus configs list|path|copy``: the experiment files shipped with the package, by name, from any folder."""

from __future__ import annotations

import argparse
from pathlib import Path

EXAMPLES = """\
examples:
  icarus configs list                       # every shipped file, with its first comment line
  icarus configs path tuned/icarus_accel    # where it is installed
  icarus configs copy accel                 # ./configs/accel.yaml, to edit
  icarus configs copy tuned/compare_accel_tuned my_configs   # with the files it refers to
  icarus train accel                        # a shipped name works wherever a CONFIG is asked for
"""


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "configs",
        help="list, locate or copy the shipped experiment files",
        description=(
            "The experiment, comparison, reproduction, tune and ablation files shipped with the package "
            "(configs/, configs/tuned/, configs/ablations/), found by name from any directory. A name is "
            "the file's path below configs/, with or without .yaml."
        ),
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    actions = parser.add_subparsers(title="actions", metavar="ACTION", dest="action", required=True)
    actions.add_parser("list", help="every shipped config with its first comment line").set_defaults(func=run_list)
    path = actions.add_parser("path", help="print the installed path of a shipped config")
    path.add_argument("name", help="e.g. accel, tuned/icarus_accel")
    path.set_defaults(func=run_path)
    copy = actions.add_parser("copy", help="copy a shipped config, and the files it refers to, into DIR")
    copy.add_argument("name", help="e.g. accel, tuned/compare_accel_tuned")
    copy.add_argument("dir", nargs="?", type=Path, default=Path("configs"), help="target folder (default: %(default)s)")
    copy.add_argument("--force", action="store_true", help="overwrite files that exist")
    copy.set_defaults(func=run_copy)


def run_list(args: argparse.Namespace) -> int:
    from icarus_common.errors import UserError
    from lab.run.shipped import config_root, first_comment, shipped_names

    root = config_root()
    if root is None:
        raise UserError("no shipped configs found (is the package installed?)")
    names = shipped_names(root)
    width = max(len(name) for name in names)
    print(f"shipped configs in {root}:")
    for name in names:
        print(f"  {name:<{width}}  {first_comment(root / name)}".rstrip())
    return 0


def run_path(args: argparse.Namespace) -> int:
    from lab.run.shipped import shipped_config

    print(shipped_config(args.name))
    return 0


def run_copy(args: argparse.Namespace) -> int:
    from lab.run.shipped import copy_shipped

    for target in copy_shipped(args.name, args.dir, overwrite=args.force):
        print(f"wrote {target}")
    return 0
