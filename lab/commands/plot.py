"""``icarus plot RUN``: the paper's speed-versus-distance figure of a run, and lap times per lap."""

from __future__ import annotations

import argparse
from pathlib import Path

EXAMPLES = """\
examples:
  icarus plot runs/accel-0
  icarus plot runs/accel-0 --out figure4.png
"""


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "plot",
        help="plot robot speed against distance while learning",
        description=(
            "Plot robot speed (ft/s) against cumulative distance (ft) from a run's trajectory log, "
            "as in the paper's Figures 4 and 5: the speed limit is drawn and each lap reset shows "
            "as a downward spike. A run of 5 laps or more also gets lap_times.png: the lap time of "
            "every lap, the laps that did not finish (crashed, timed out, cut off) marked."
        ),
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("run", type=Path, help="run folder")
    parser.add_argument(
        "--out",
        type=Path,
        help="image file (default: RUN/speed_vs_distance.png; the lap-time figure goes beside it as <OUT>_lap_times)",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from icarus_common.errors import UserError
    from lab.measure.plots import plot_run_figures
    from lab.run.run_folder import RunFolder, check_folder_path, check_output_file

    run = RunFolder(check_folder_path(args.run, "RUN"))
    if args.out is not None:
        check_output_file(args.out, "--out")
    if not run.trajectory.is_file():
        raise UserError(f"{args.run} has no {run.TRAJECTORY}: not a run folder, or the run logged no step yet")
    if not run.is_run():
        raise UserError(f"{args.run} is not a run folder (no {run.CONFIG})")
    for path in plot_run_figures(args.run, args.out):
        print(path)
    return 0
