"""Steps per second of an environment locally versus through RemoteEnv over loopback (issue #7).

    python benchmarks/remote_speed.py                       # pharos-accel-v0
    python benchmarks/remote_speed.py --env-id CartPole-v1 --steps 20000 --json

The remote server is a real ``icarus serve-env`` subprocess on a free 127.0.0.1 port (stopped with
SIGTERM at the end), so the figures include both processes' work as in real use. Both runs take
the same seeded random actions. Each is repeated ``--repeats`` times and the fastest is kept.
Target: remote overhead under 1 ms per step, so that remote keeps more than half of local
throughput for pharos-accel-v0. ``--check`` exits 1 if the overhead target is missed.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

TARGET_OVERHEAD_S = 1e-3


def run_steps(env, actions, seed: int) -> float:
    """Seconds for len(actions) steps (resetting at episode ends; resets are counted in the time)."""
    env.reset(seed=seed)
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return time.perf_counter() - start


def best_rate(env, actions, seed: int, repeats: int) -> float:
    return max(len(actions) / run_steps(env, actions, seed) for _ in range(repeats))


def start_server(env_id: str, env_config: str | None) -> tuple[subprocess.Popen, str]:
    command = [sys.executable, "-m", "lab.cli", "serve-env", env_id, "--port", "0", "--log-level", "WARNING"]
    if env_config:
        command += ["--env-config", env_config]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen(command, cwd=ROOT, env=env, stdout=subprocess.PIPE, stdin=subprocess.DEVNULL)
    ready, _, _ = select.select([proc.stdout], [], [], 60)
    line = proc.stdout.readline().decode() if ready else ""
    match = re.search(r" on (\S+):(\d+) ", line)
    if not match:
        proc.kill()
        proc.wait(10)
        raise SystemExit(f"remote_speed: the server did not start (stdout {line!r})")
    return proc, f"{match.group(1)}:{match.group(2)}"


def stop_server(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(10)
    proc.stdout.close()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env-id", default="pharos-accel-v0", help="env to measure (default: %(default)s)")
    parser.add_argument("--env-config", metavar="JSON", help="config mapping for gym.make(id, config=...)")
    parser.add_argument("--steps", type=int, default=5000, help="steps per run (default: %(default)s)")
    parser.add_argument("--repeats", type=int, default=3, help="runs of each kind, fastest kept (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    parser.add_argument("--check", action="store_true", help="exit 1 if the remote overhead is 1 ms/step or more")
    args = parser.parse_args(argv)

    import gymnasium as gym

    import envs  # noqa: F401 - registers the Pharos/R ids
    from pharos_remote import RemoteEnv

    config = json.loads(args.env_config) if args.env_config else None
    try:
        local = gym.make(args.env_id, **({"config": config} if config else {}))
    except gym.error.Error as error:
        raise SystemExit(f"remote_speed: cannot make {args.env_id!r}: {error} (try --env-id CartPole-v1)") from None
    local.action_space.seed(args.seed)
    actions = [local.action_space.sample() for _ in range(args.steps)]

    local_rate = best_rate(local, actions, args.seed, args.repeats)
    local.close()

    proc, address = start_server(args.env_id, args.env_config)
    try:
        remote = RemoteEnv(address, env_id=args.env_id)
        remote_rate = best_rate(remote, actions, args.seed, args.repeats)
        pings = 2000
        start = time.perf_counter()
        for _ in range(pings):
            remote.ping()
        round_trip = (time.perf_counter() - start) / pings
        remote.close()
    finally:
        stop_server(proc)

    overhead = 1 / remote_rate - 1 / local_rate
    result = {
        "env_id": args.env_id,
        "steps": args.steps,
        "local_steps_per_s": round(local_rate, 1),
        "remote_steps_per_s": round(remote_rate, 1),
        "remote_over_local": round(remote_rate / local_rate, 3),
        "overhead_ms_per_step": round(overhead * 1e3, 4),
        "ping_round_trip_ms": round(round_trip * 1e3, 4),
        "target_overhead_ms": TARGET_OVERHEAD_S * 1e3,
        "meets_target": overhead < TARGET_OVERHEAD_S,
    }
    if args.json:
        print(json.dumps(result))
    else:
        print(
            f"env {args.env_id}: {args.steps} steps x {args.repeats} runs (fastest kept), loopback, "
            "server in a subprocess"
        )
        print(f"  local   {local_rate:10.0f} steps/s  ({1e3 / local_rate:.4f} ms/step)")
        print(
            f"  remote  {remote_rate:10.0f} steps/s  ({1e3 / remote_rate:.4f} ms/step), "
            f"{remote_rate / local_rate:.1%} of local"
        )
        verdict = "met" if result["meets_target"] else "MISSED"
        print(
            f"  overhead {overhead * 1e3:.4f} ms/step (target < {TARGET_OVERHEAD_S * 1e3:g} ms): {verdict}; "
            f"bare ping round trip {round_trip * 1e3:.4f} ms"
        )
    return 1 if args.check and not result["meets_target"] else 0


if __name__ == "__main__":
    sys.exit(main())
