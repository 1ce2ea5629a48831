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
  icarus evaluate runs/multilane_v1-0 --episodes 20 --traffic-summary   # held-out laps, their traffic, the gap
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
    parser.add_argument(
        "--seed",
        type=int,
        default=None,
        help="episode k is reset with seed+k (which may be a lap the run trained on); default: the run's "
        "held-out laps (its final_evaluation stream, lab/run/seeding.py), as icarus compare measures",
    )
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
    parser.add_argument(
        "--traffic-summary",
        action="store_true",
        help="print the evaluated laps' traffic (zombies per lap, desired speeds) and draw it next to the JSON",
    )
    parser.add_argument(
        "--no-gap", action="store_true", help="skip the training laps (the generalisation gap): half the laps"
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from icarus_common.atomic import atomic_write_text
    from icarus_common.errors import UserError
    from lab.measure.evaluation import aggregate, evaluate_target, generalisation_gap, plot_traffic, traffic_summary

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
        training_laps=not args.no_gap,
    )
    summaries = result["episodes"]
    rules = bool(summaries) and all(s.violations is not None for s in summaries)  # a street: violations too
    print(
        f"{'episode':>7} {'steps':>6} {'lap time (s)':>12} {'mean speed (ft/s)':>17} "
        f"{'above limit (s)':>15} {'collisions':>10} {'filtered':>8}" + (f" {'violations':>10}" if rules else "")
    )
    for k, s in enumerate(summaries):
        lap = f"{s.lap_time_s:.1f}" if s.lap_time_s is not None else "not done"
        print(
            f"{k:>7} {s.steps:>6} {lap:>12} {s.mean_speed_ftps:>17.1f} {s.time_above_limit_s:>15.1f} "
            f"{s.collisions:>10} {s.filtered_commands:>8}" + (f" {s.violations:>10}" if rules else "")
        )
    overall = aggregate(summaries)
    print(
        "mean lap time: "
        + (f"{overall['mean_lap_time_s']:.2f} s" if overall["mean_lap_time_s"] is not None else "no lap completed")
        + f" ({overall['laps_completed']}/{overall['episodes']} laps completed)"
    )
    if rules:
        violations = sum(s.violations for s in summaries)
        print(f"violations: {violations}, collisions: {overall['collisions']} in {len(summaries)} laps")
    if result["held_out"]:
        print(f"laps: {len(summaries)} held-out laps of run seed {result['run_seed']} (never trained on)")
    out = Path(args.out or result["default_out"])
    payload = {
        "model": str(result["model_path"]),
        "seed": args.seed,
        "held_out": result["held_out"],
        "lap_seeds": result["seeds"],
        "summary": overall,
        "episodes": [s.to_dict() for s in summaries],
    }
    if result["training_episodes"]:
        training = aggregate(result["training_episodes"])
        gap = generalisation_gap(overall, training)
        payload["training_laps"] = {"summary": training, "episodes": [s.to_dict() for s in result["training_episodes"]]}
        payload["generalisation_gap"] = gap
        print(f"{'':<22} {'evaluated':>10} {'training':>10} {'gap':>8}")
        for key, label in (
            ("mean_lap_time_s", "lap time (s)"),
            ("mean_speed_ftps", "mean speed (ft/s)"),
            ("collisions_per_lap", "collisions / lap"),
            ("filtered_per_lap", "filtered / lap"),
        ):
            a, b, d = overall.get(key), training.get(key), gap.get(key)
            print(f"{label:<22} {_num(a):>10} {_num(b):>10} {_num(d):>8}")
    if args.traffic_summary:
        traffic = traffic_summary(result["traffic"])
        if traffic is None:
            print("traffic: fixed (the zombies.* traffic: every lap is the same lap)")
        else:
            picture = plot_traffic(traffic, out.with_name(out.stem + ".traffic.png"), title=str(args.target))
            print(
                f"traffic over {traffic['laps']} laps: {traffic['count_mean']:.1f} zombies a lap "
                f"({traffic['count_range'][0]}..{traffic['count_range'][1]}), desired speeds "
                + (
                    f"{traffic['speed_range_ftps'][0]:.1f}..{traffic['speed_range_ftps'][1]:.1f} ft/s"
                    if traffic["speed_range_ftps"]
                    else "(no zombie)"
                )
                + f"; drawn in {picture}"
            )
            payload["traffic"] = traffic
    if result["videos"]:
        payload["videos"] = [str(v) for v in result["videos"]]
        from lab.measure.video import mp4_available

        pace = "real time" if args.speed_up == 1 else f"{args.speed_up:g}x real time"
        note = "" if mp4_available() else " (GIF only: install moviepy for MP4)"
        print(f"videos at {pace} in {args.video}: {', '.join(v.name for v in result['videos'])}{note}")
    atomic_write_text(out, json.dumps(payload, indent=2) + "\n")
    print(f"written to {out}")
    return 0


def _num(value) -> str:
    return "-" if value is None else f"{value:.2f}"
