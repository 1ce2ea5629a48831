"""``icarus compare CONFIG``: methods side by side on one task, seeds and budget."""

from __future__ import annotations

import argparse
from pathlib import Path

from lab.run.backends import add_backend_arguments

EXAMPLES = """\
examples:
  icarus compare configs/compare_accel.yaml
  icarus compare configs/compare_multilane.yaml --seeds 3 --out results/multilane-quick
  icarus compare configs/compare_multilane.yaml --reanalyse results/multilane-quick --out /tmp/again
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
            "commands, training time and env steps/s, each with a 95% bootstrap CI."
        ),
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("config", type=Path, help="comparison YAML file")
    parser.add_argument("--seeds", type=int, help="runs per method (default: the file's)")
    parser.add_argument("--budget", type=int, help="real steps per run (default: the file's)")
    parser.add_argument("--workers", type=int, help="processes (default: the file's)")
    parser.add_argument("--out", type=Path, help="output folder (default: results/<name>)")
    parser.add_argument(
        "--reanalyse",
        type=Path,
        metavar="DIR",
        help="train nothing: re-measure the comparison already in DIR and write the analysis to --out",
    )
    add_backend_arguments(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from icarus_common.errors import UserError
    from lab.experiments.comparison import compare, load_compare_config, markdown_table, reanalyse
    from lab.run.backends import check_backend

    for flag in ("seeds", "budget", "workers"):
        value = getattr(args, flag)
        if value is not None and value < 1:
            raise UserError(f"--{flag} must be at least 1, got {value}")
    check_backend(args.backend, args.address)
    config, methods = load_compare_config(args.config)
    updates = {"seeds": args.seeds, "workers": args.workers, "budget_timesteps": args.budget}
    config = config.model_copy(update={k: v for k, v in updates.items() if v is not None})
    if args.budget is not None:
        for data in methods.values():
            data["budget"] = {"timesteps": args.budget}
    out = args.out or Path("results") / config.name
    if args.reanalyse:
        summary = reanalyse(config, args.reanalyse, out)
    else:
        summary = compare(config, methods, out, backend=args.backend, address=args.address)
    print(markdown_table(summary))
    print(f"written to {out}: table.md, comparison.csv, summary.json, learning_curves.png")
    return 0
