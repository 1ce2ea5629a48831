"""``icarus reproduce``: the paper's section 4 experiment (bias from past experience)."""

from __future__ import annotations

import argparse
from pathlib import Path

from lab.commands.compare import add_progress_arguments, check_counts
from lab.run.backends import add_backend_arguments

EXAMPLES = """\
examples:
  icarus reproduce                       # 12 runs per condition, like the paper, into runs/reproduce/12
  icarus reproduce --runs 30             # into runs/reproduce/30; run again to resume an interrupted one
  icarus reproduce --runs 30 --reanalyse runs/reproduce/30 --out runs/stretch-3500 \\
      --set settling.min_stretch_ft=3500
  icarus reproduce --reanalyse runs/reproduce/100 --sensitivity --out runs/reproduce/100-sensitivity  # after --runs 100
  icarus reproduce --ablation configs/ablations/reacceleration.yaml   # runs/ablations/*, after --runs 100
  icarus reproduce --ablation configs/ablations/initial_q.yaml        # runs/ablations/initial-q/table.md

An interrupted reproduction (Ctrl-C, SIGTERM, a lost machine) resumes when run again into the same
--out: the finished runs are kept and the others trained. The folders in results/ are the committed
tables and summaries, without run folders: training into one is refused and --reanalyse needs a
reproduction you ran (diff runs/reproduce/12/table.md results/reproduce/12/table.md).
"""

#: the default config, shipped with the package (lab.run.shipped): found from any working directory
DEFAULT_CONFIG = "reproduce.yaml"


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "reproduce",
        help="reproduce the paper's bias-from-past-experience result",
        description=(
            "Train Icarus N times without and N times with bias from past experience on "
            "pharos-accel-v0 (same seeds, same budget, both cores), measure each run's settling "
            "distance and write a table (mean, std, 95% bootstrap CI, the paired reduction with its "
            "CI, the paper's figures beside them) and Figure 4/5-style plots."
        ),
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--config",
        type=Path,
        help=f"reproduction config (default: the package's configs/{DEFAULT_CONFIG}, from any directory)",
    )
    parser.add_argument("--runs", type=int, help="runs per condition (default: the config's, 12)")
    parser.add_argument("--out", type=Path, help="output folder (default: runs/reproduce/<runs>; run again to resume)")
    parser.add_argument("--workers", type=int, help="processes (default: the config's, 2)")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a reproduction config value, e.g. settling.min_stretch_ft=2000 (repeatable)",
    )
    parser.add_argument(
        "--reanalyse",
        type=Path,
        metavar="DIR",
        help="do not train: re-measure the runs of an earlier reproduction in DIR (e.g. with another "
        "--set settling.*) and write the analysis to --out",
    )
    add_progress_arguments(parser)
    add_backend_arguments(parser)
    parser.add_argument(
        "--sensitivity",
        action="store_true",
        help="with --reanalyse DIR (100 runs per condition): re-measure its first 12, 30 and 100 runs under "
        "every knob of the settling definition and write sensitivity.md and sensitivity.json to --out",
    )
    parser.add_argument(
        "--ablation",
        type=Path,
        metavar="FILE",
        help="an ablation file (rows of overrides, configs/ablations/): train each row into "
        "ROOT/ablations/<row> (re-measure it if it already holds runs) and write "
        "ROOT/ablations/<table>/table.md (the file's table:, default reacceleration), the baseline row from "
        "--reanalyse (default ROOT/reproduce/100); ROOT is --out, default runs",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from icarus_common.errors import UserError
    from lab.experiments.reproduction import load_reproduce_config, markdown_table, reproduce, sensitivity
    from lab.run.backends import check_backend
    from lab.run.run_folder import check_file_path
    from lab.run.sweep import show_progress

    check_counts(args, ("runs", "workers"))
    if args.config is None:
        from lab.run.shipped import shipped_config

        try:
            args.config = shipped_config(DEFAULT_CONFIG)
        except FileNotFoundError as error:
            raise UserError(str(error)) from None
    check_backend(args.backend, args.address)
    check_file_path(args.config, "--config", must_exist=False)
    config, base = load_reproduce_config(args.config, args.overrides)
    updates = {k: v for k, v in {"runs": args.runs, "workers": args.workers}.items() if v is not None}
    config = config.model_copy(update=updates)
    if args.ablation is not None:
        check_file_path(args.ablation, "--ablation")
        from icarus_common.errors import validate_model
        from lab.experiments.reproduction import AblationConfig, ablation
        from lab.run.yaml_io import load_yaml_file

        root = args.out or Path("runs")  # results/ only when named: its rows keep no run folders
        rows = validate_model(AblationConfig, load_yaml_file(args.ablation), source=str(args.ablation))
        ablation(config, base, rows, root, baseline=args.reanalyse or root / "reproduce" / "100")
        print((root / "ablations" / rows.table / "table.md").read_text(), end="")
        return 0
    args.out = args.out or Path("runs") / "reproduce" / str(config.runs)
    if args.sensitivity:
        if args.reanalyse is None:
            raise UserError("--sensitivity re-measures a finished reproduction: give --reanalyse DIR")
        document = sensitivity(config, base, args.reanalyse, args.out)
        print((args.out / "sensitivity.md").read_text(), end="")
        print(f"written to {args.out}: sensitivity.md, sensitivity.json ({len(document['rows'])} criteria)")
        return 0
    summary = reproduce(
        config,
        base,
        args.out,
        reanalyse=args.reanalyse,
        backend=args.backend,
        address=args.address,
        progress=show_progress(args.progress),
    )
    print("\n\n".join(markdown_table(summary).split("\n\n")[:3]))  # settling and reduction; the rest: the file
    print(f"full table in {args.out / 'table.md'}; also summary.json, settling.csv, {', '.join(summary['figures'])}")
    return 0
