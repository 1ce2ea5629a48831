"""``icarus tune CONFIG``: an Optuna study of an experiment's hyperparameters (lab/experiments/tuning.py)."""

from __future__ import annotations

import argparse
from pathlib import Path

from lab.commands.compare import add_progress_arguments, check_counts
from lab.run.backends import add_backend_arguments

EXAMPLES = """\
examples:
  icarus tune configs/tune_icarus_accel.yaml --trials 12     # into runs/tune/icarus_accel
  icarus tune configs/tune_dqn_accel.yaml --trials 4 --out runs/tune/dqn_accel   # 4 more, same study
  icarus tune configs/tune_dqn_accel.yaml --workers 8 --backend ray --address auto \\
      --storage postgresql://user:pw@db-host/optuna
  icarus train runs/tune/dqn_accel/best.yaml

Each finished trial is one line; a failing trial is recorded as FAIL and the study goes on.
An interrupted study resumes when run again into the same --out. results/tune/<study> holds the
committed studies (study.db included): an --out there adds trials to them.
"""


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "tune",
        help="tune an experiment's hyperparameters with Optuna",
        description=(
            "Search the ranges of a tune file's search section with Optuna (TPE, median pruning on the "
            "in-training evaluations). Each trial trains --seeds runs and is scored by the mean held-out "
            "lap time plus collision and speed-limit penalties. The study is stored in DIR/study.db "
            "(or --storage URL): re-running with the same --out adds trials. Writes best.yaml (for "
            "icarus train), trials.csv, summary.json, optimization_history.png and param_importances.png."
        ),
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("config", type=Path, help="tune file: an experiment file with search: and tune: sections")
    parser.add_argument("--trials", type=int, help="trials to add to the study (default: the file's, 12)")
    parser.add_argument("--seeds", type=int, help="training runs per trial (default: the file's, 1)")
    parser.add_argument("--workers", type=int, help="trials at once (default: the file's, 1)")
    parser.add_argument("--out", type=Path, help="output folder (default: runs/tune/<name>; run again to add trials)")
    parser.add_argument(
        "--storage", metavar="URL", help="Optuna RDB URL of the study (default: sqlite:///DIR/study.db)"
    )
    add_progress_arguments(parser)
    add_backend_arguments(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lab.experiments.tuning import check_storage, load_tune_spec, tune, tune_out
    from lab.run.backends import check_backend
    from lab.run.run_folder import check_file_path, check_folder_path
    from lab.run.sweep import show_progress

    check_counts(args, ("trials", "seeds", "workers"))
    check_backend(args.backend, args.address)
    check_file_path(args.config, "CONFIG", must_exist=False)
    if args.out is not None:
        check_folder_path(args.out, "--out")
    if args.storage is not None:
        check_storage(args.storage)
    updates = {k: getattr(args, k) for k in ("trials", "seeds", "workers", "storage") if getattr(args, k) is not None}
    spec = load_tune_spec(args.config, updates)
    out = args.out or tune_out(spec)
    summary = tune(spec, out, backend=args.backend, address=args.address, progress=show_progress(args.progress))
    print(
        f"study {summary['study_name']!r}: {summary['trials']} trials {summary['states']}; best trial "
        f"{summary['best_trial']}, objective {summary['best_value']:.3f}, {summary['best_params']}"
    )
    print(f"written to {out}: best.yaml, trials.csv, summary.json, {', '.join(summary['figures'])}")
    return 0
