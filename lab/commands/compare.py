"""``icarus compare CONFIG``: methods side by side on one task, seeds and budget."""

from __future__ import annotations

import argparse
from pathlib import Path

from lab.run.backends import add_backend_arguments

EXAMPLES = """\
examples:
  icarus compare configs/compare_accel.yaml                  # into runs/compare_accel
  icarus compare configs/compare_multilane.yaml --seeds 3 --out runs/multilane-quick
  icarus compare configs/compare_multilane.yaml --seeds 3 --out runs/multilane-quick   # again: resumes
  icarus compare configs/compare_multilane.yaml --reanalyse runs/multilane-quick --out /tmp/again

An interrupted comparison (Ctrl-C, SIGTERM, a lost machine) resumes when run again into the same
--out: the finished runs are kept and the others trained. The folders in results/ are the committed
tables and summaries, without run folders: training into one is refused (nothing to resume) and
--reanalyse needs a comparison you ran. Compare your own with the committed one:
  diff runs/compare_accel/table.md results/compare_accel/table.md
"""


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "compare",
        help="compare methods on the same task, seeds and budget",
        description=(
            "Train every method of a comparison file with the same env, seeds and budget (real "
            "environment steps) on both cores, then write table.md, comparison.csv, summary.json "
            "and learning_curves.png: steps until the lap time comes within 5% of the reference "
            "driver's, final lap time, mean speed, time above the limit, collisions, filtered "
            "commands, training time and env steps/s, each with a 95% bootstrap CI. The terminal "
            "gets a short summary; the full table is in table.md."
        ),
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("config", type=Path, help="comparison YAML file")
    parser.add_argument("--seeds", type=int, help="runs per method (default: the file's)")
    parser.add_argument("--budget", type=int, help="real steps per run (default: the file's)")
    parser.add_argument("--workers", type=int, help="processes (default: the file's)")
    parser.add_argument("--out", type=Path, help="output folder (default: runs/<name>; run again to resume)")
    parser.add_argument(
        "--reanalyse",
        type=Path,
        metavar="DIR",
        help="train nothing: re-measure the comparison already in DIR and write the analysis to --out",
    )
    add_progress_arguments(parser)
    add_backend_arguments(parser)
    parser.set_defaults(func=run)


def add_progress_arguments(parser) -> None:
    """``--progress`` / ``--no-progress``: a bar with an ETA over the jobs (default: on a terminal only)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument(
        "--progress", dest="progress", action="store_true", default=None, help="a progress bar over the runs"
    )
    group.add_argument(
        "--no-progress", dest="progress", action="store_false", help="no bar (the default when stderr is no terminal)"
    )


def check_counts(args: argparse.Namespace, flags: tuple[str, ...]) -> None:
    from icarus_common.errors import UserError

    for flag in flags:
        value = getattr(args, flag)
        if value is not None and value < 1:
            raise UserError(f"--{flag} must be at least 1, got {value}")


def run(args: argparse.Namespace) -> int:
    from lab.experiments.comparison import compare, load_compare_config, reanalyse, terminal_summary
    from lab.run.backends import check_backend
    from lab.run.run_folder import check_file_path
    from lab.run.sweep import show_progress

    check_counts(args, ("seeds", "budget", "workers"))
    check_backend(args.backend, args.address)
    check_file_path(args.config, "CONFIG", must_exist=False)
    config, methods = load_compare_config(args.config)
    updates = {"seeds": args.seeds, "workers": args.workers, "budget_timesteps": args.budget}
    config = config.model_copy(update={k: v for k, v in updates.items() if v is not None})
    if args.budget is not None:
        for data in methods.values():
            data["budget"] = {"timesteps": args.budget}
    out = args.out or Path("runs") / config.name
    if args.reanalyse:
        summary = reanalyse(config, args.reanalyse, out)
    else:
        summary = compare(
            config, methods, out, backend=args.backend, address=args.address, progress=show_progress(args.progress)
        )
    print(terminal_summary(summary))
    print(f"full table in {out / 'table.md'}; also comparison.csv, summary.json, learning_curves.png")
    return 0
