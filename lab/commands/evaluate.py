"""``icarus evaluate RUN_OR_MODEL``: headless greedy episodes and their driving summary."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

EXAMPLES = """\
examples:
  icarus evaluate runs/accel-0
  icarus evaluate runs/accel-0/checkpoints/model_4000_steps.npz --episodes 5
  icarus evaluate runs/accel-0 --video videos/accel      # one animated GIF per episode, real time
  icarus evaluate runs/accel-0 --video videos/accel --speed-up 4   # 4x real time
"""


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "evaluate",
        help="run greedy evaluation episodes of a trained agent",
        description=(
            "Drive greedy episodes (laps) with a trained agent, headless, and print a summary: "
            "lap time, mean speed, time above the speed limit, collisions and filtered commands. "
            "The summary is also written as JSON (RUN/evaluation.json, or --out)."
        ),
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("target", type=Path, metavar="RUN_OR_MODEL", help="run folder or saved model file")
    parser.add_argument("--episodes", type=int, default=3, help="episodes to drive (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=0, help="episode k is reset with seed+k (default: %(default)s)")
    parser.add_argument("--config", type=Path, help="experiment file, for a model file outside its run folder")
    parser.add_argument(
        "--video",
        type=Path,
        metavar="DIR",
        help="film each episode in DIR: an animated GIF with a readout (time, speed, limit, lap, command, "
        "filter) and a strip map of the segment; an MP4 too where moviepy is installed",
    )
    parser.add_argument(
        "--speed-up",
        type=float,
        default=1.0,
        metavar="X",
        help="video playback at X times real time (default: %(default)g, real time)",
    )
    parser.add_argument("--out", type=Path, help="JSON summary file (default: RUN/evaluation.json)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from icarus.atomic import atomic_write_text
    from icarus.errors import UserError
    from lab.evaluation import aggregate, evaluate_target

    if args.episodes < 1:
        raise UserError(f"--episodes must be at least 1, got {args.episodes}")
    if not args.speed_up > 0:
        raise UserError(f"--speed-up must be positive, got {args.speed_up}")
    result = evaluate_target(
        args.target,
        episodes=args.episodes,
        seed=args.seed,
        config_path=args.config,
        video_dir=args.video,
        speed_up=args.speed_up,
    )
    summaries = result["episodes"]
    print(
        f"{'episode':>7} {'steps':>6} {'lap time (s)':>12} {'mean speed (ft/s)':>17} "
        f"{'above limit (s)':>15} {'collisions':>10} {'filtered':>8}"
    )
    for k, s in enumerate(summaries):
        lap = f"{s.lap_time_s:.1f}" if s.lap_time_s is not None else "not done"
        print(
            f"{k:>7} {s.steps:>6} {lap:>12} {s.mean_speed_ftps:>17.1f} {s.time_above_limit_s:>15.1f} "
            f"{s.collisions:>10} {s.filtered_commands:>8}"
        )
    overall = aggregate(summaries)
    print(
        "mean lap time: "
        + (f"{overall['mean_lap_time_s']:.2f} s" if overall["mean_lap_time_s"] is not None else "no lap completed")
        + f" ({overall['laps_completed']}/{overall['episodes']} laps completed)"
    )
    out = args.out or result["default_out"]
    payload = {
        "model": str(result["model_path"]),
        "seed": args.seed,
        "summary": overall,
        "episodes": [s.to_dict() for s in summaries],
    }
    if result["videos"]:
        payload["videos"] = [str(v) for v in result["videos"]]
        from lab.video import mp4_available

        pace = "real time" if args.speed_up == 1 else f"{args.speed_up:g}x real time"
        note = "" if mp4_available() else " (GIF only: install moviepy for MP4)"
        print(f"videos at {pace} in {args.video}: {', '.join(v.name for v in result['videos'])}{note}")
    atomic_write_text(out, json.dumps(payload, indent=2) + "\n")
    print(f"written to {out}")
    return 0
