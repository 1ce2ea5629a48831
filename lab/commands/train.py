"""``icarus train CONFIG``: learn from an experiment file into a run folder."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

EXAMPLES = """\
examples:
  icarus train configs/accel.yaml
  icarus train configs/accel_bias.yaml --seed 3 --out runs/bias-3
  icarus train configs/accel.yaml --set agent.alpha=0.3 --set budget.laps=10
  icarus train --resume runs/accel-0        # continue a killed run from its newest checkpoint
  icarus train --resume runs/accel-0 --set budget.laps=20   # extend a run to a larger budget

A resume of a run that has reached its budget says so and changes nothing (exit status 0).
"""


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "train",
        help="train an agent from an experiment file",
        description=(
            "Train the agent an experiment file describes. The run folder receives the resolved "
            "config, monitor.csv, trajectory.csv, checkpoints, evaluations.npz (when "
            "evaluation.interval > 0), the final model, the speed-versus-distance figure and, for a "
            "run of 5 laps or more, lap_times.png."
        ),
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("config", nargs="?", type=Path, help="experiment YAML file")
    parser.add_argument("--seed", type=int, help="override the file's seed")
    parser.add_argument("--out", type=Path, help="run folder (default: the file's output.folder)")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one config value, e.g. agent.alpha=0.3 (repeatable)",
    )
    parser.add_argument(
        "--resume",
        type=Path,
        metavar="RUN",
        help="continue RUN from its newest checkpoint; with --set budget.timesteps=N or budget.laps=N, "
        "extend it to that budget",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar or progress lines")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from icarus_common.errors import UserError
    from lab.run.experiment import load_experiment_config
    from lab.run.training import resume, train

    if args.resume is not None:
        if args.config is not None or args.seed is not None or args.out is not None:
            raise UserError("--resume RUN takes no CONFIG, --seed, --out or --set: the run keeps its own config")
        result = resume(args.resume, args.overrides, progress=not args.no_progress)
        if result.complete:
            print(
                f"{result.run_dir} is complete ({result.num_timesteps} steps, {result.laps} laps, its budget "
                f"reached); nothing changed. Extend it with --set budget.timesteps=N or --set budget.laps=N",
                file=sys.stdout,
            )
            return 0
    else:
        if args.config is None:
            raise UserError("train needs a CONFIG file (or --resume RUN)")
        from lab.run.run_folder import check_file_path

        check_file_path(args.config, "CONFIG", must_exist=False)
        overrides = list(args.overrides)
        if args.seed is not None:
            overrides.append(f"seed={args.seed}")
        config = load_experiment_config(args.config, overrides)
        result = train(config, args.out, progress=not args.no_progress)
    print(
        f"trained {result.num_timesteps} steps ({result.laps} laps) in {result.wall_time_s:.1f} s; "
        f"run folder {result.run_dir}, model {result.model_path}",
        file=sys.stdout,
    )
    return 0
