"""The paper's Figures 4 and 5 reconstructed from their descriptions, to read the settling definitions.

The paper's figures are not in its text, so the traces here are built from what sections 3 and 4
say about them, each rule from one sentence (nothing here is measured):

* laps of 3500 ft from 0 ft/s, the 7 commands held for a 0.5 s decision (speeds on the 2.5 ft/s
  lattice, ``v*`` = 65 ft/s under the 66 ft/s limit);
* "the first time that Icarus starts from rest it accelerates slowly": the first climb rises at a
  slow constant rate, chosen so that the trace first reaches ``v*`` at a given distance;
* "when its speed is reset to zero (after 3500 ft) it accelerates rapidly to reach the speed it had
  been at before the reset", "in the region of 15 ft/s^2": +10 and +5 ft/s moves in turn (15 ft/s^2)
  up to the speed held before the reset, then on as before;
* "once the robot reaches the speed limit it oscillates about that speed", for two reasons, coarse
  control and "the rest of the time [10%], it selects a move randomly": at ``v*`` each decision is a
  uniformly random command with probability 0.1, otherwise the move back towards ``v*``.

Two behaviours the paper does not describe, but which the project's runs show (docs/reproduction.md),
can be added: the lap after the first arrival spent 5 ft/s below ``v*``, and one
excursion to 95 ft/s (three +20 ft/s^2 moves) in a later lap. Both settling definitions
(:class:`lab.measure.settling.SettlingCriterion` and its ``lenient()``) are applied to every trace:

    python -m lab.experiments.paper_traces --out results/reproduce/paper-traces
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from icarus_common.atomic import atomic_write_text
from lab.measure.plots import plot_runs_grid
from lab.measure.settling import SettlingCriterion, settling_point

DT_S = 0.5
LAP_FT = 3500.0
V_STAR = 65.0
LIMIT = 66.0
#: the speed change of each command over one decision (ft/s): -20 .. +20 ft/s^2 x 0.5 s
MOVES = (-10.0, -5.0, -2.5, 0.0, 2.5, 5.0, 10.0)
#: the paper's climb after a reset: +10 and +5 ft/s in turn, 15 ft/s^2 on average
RESET_CLIMB = (10.0, 5.0)
PAPER_FT = {"without bias": 4897.0, "with bias": 3436.0}
#: the root of the reconstruction's random moves
RECONSTRUCTION_SEED = 0


@dataclass(frozen=True)
class Scenario:
    """One reconstructed behaviour: ``below_laps`` laps at ``v* - 5`` after the first arrival, and
    a 95 ft/s excursion in lap ``speeding_lap`` (0-based; None: none)."""

    name: str
    below_laps: int = 0
    speeding_lap: int | None = None


SCENARIOS = (
    Scenario("as described"),
    Scenario("+ a lap at 60 ft/s after arriving", below_laps=1),
    Scenario("+ one excursion to 95 ft/s in lap 6", speeding_lap=5),
)


def _toward(speed: float, target: float) -> float:
    """The largest move that brings ``speed`` towards ``target`` without passing it."""
    gap = target - speed
    return max((m for m in MOVES if abs(m) <= abs(gap) and m * gap >= 0), key=abs)


def trace(
    first_climb_ftps2: float,
    scenario: Scenario = SCENARIOS[0],
    *,
    rng: np.random.Generator | None = None,
    epsilon: float = 0.1,
    laps: int = 8,
) -> dict[str, np.ndarray]:
    """One reconstructed run (``rng`` None: no random moves): per decision the speed after it, the
    lap and the cumulative distance, as the trajectory log has them."""
    speeds: list[float] = []
    lap_of: list[int] = []
    distance: list[float] = []
    total, ramp, v, arrived = 0.0, 0.0, 0.0, None  # ramp: the slow first climb's continuous speed
    for lap in range(laps):
        below = arrived is not None and 0 < lap - arrived <= scenario.below_laps
        target = V_STAR - 5.0 if below else V_STAR
        held = v if arrived is None else target  # "the speed it had been at before the reset"
        v, at, climbing, k, boosts = 0.0, 0.0, held > 0, 0, 3 if lap == scenario.speeding_lap else 0
        while at < LAP_FT:
            if climbing:
                new = min(v + RESET_CLIMB[k % 2], held)
                k, climbing = k + 1, new < held
            elif arrived is None:
                ramp = max(ramp, v) + first_climb_ftps2 * DT_S
                new = min(2.5 * np.floor(ramp / 2.5), V_STAR)
                arrived = lap if new >= V_STAR else None
            elif boosts and at >= LAP_FT / 2:
                new, boosts = v + 10.0, boosts - 1
            elif rng is not None and rng.random() < epsilon:
                new = v + MOVES[int(rng.integers(len(MOVES)))]
            else:
                new = v + _toward(v, target)
            new = float(np.clip(new, 0.0, 120.0))
            at += (v + new) / 2 * DT_S
            total += (v + new) / 2 * DT_S
            v = new
            speeds.append(v)
            lap_of.append(lap)
            distance.append(total)
    return {"speed_ftps": np.array(speeds), "lap": np.array(lap_of), "cumulative_distance_ft": np.array(distance)}


def arrival_ft(columns: dict[str, np.ndarray]) -> float:
    """Where the trace first reaches ``v*``."""
    return float(columns["cumulative_distance_ft"][int(np.argmax(columns["speed_ftps"] >= V_STAR))])


def first_climb_for(arrival: float) -> float:
    """The slow first climb's rate (ft/s^2) whose trace, without random moves, first reaches ``v*`` at
    ``arrival`` ft (bisection; arrival falls as the rate rises)."""
    low, high = 0.05, 20.0
    for _ in range(60):
        mid = (low + high) / 2
        low, high = (mid, high) if arrival_ft(trace(mid)) > arrival else (low, mid)
    return (low + high) / 2


def random_moves(count: int) -> list[np.random.Generator]:
    """One generator per trace, spawned from one ``SeedSequence``; trace ``i`` of every scenario gets
    the same draws, so scenarios differ only by the behaviour they add."""
    return [np.random.default_rng(child) for child in np.random.SeedSequence(RECONSTRUCTION_SEED).spawn(count)]


def reconstruct(seeds: int = 100) -> dict:
    """Every scenario, its first climb set so that the trace first reaches ``v*`` where the paper puts
    each condition's mean settling distance, ``seeds`` traces of random moves each, measured under
    both definitions."""
    definitions = {"strict": SettlingCriterion(), "lenient": SettlingCriterion.lenient()}
    rows = []
    for condition, paper in PAPER_FT.items():
        rate = first_climb_for(paper)
        for scenario in SCENARIOS:
            traces = [trace(rate, scenario, rng=rng) for rng in random_moves(seeds)]
            cell = {"condition": condition, "paper_ft": paper, "first_climb_ftps2": rate, "scenario": scenario.name}
            cell["arrival_ft"] = float(np.mean([arrival_ft(t) for t in traces]))
            for name, criterion in definitions.items():
                found = [
                    settling_point(
                        t["cumulative_distance_ft"], t["speed_ftps"], t["lap"], target_ftps=V_STAR, criterion=criterion
                    )
                    for t in traces
                ]
                driven = [float(t["cumulative_distance_ft"][-1]) for t in traces]
                cell[name] = {
                    "settled": sum(f.settled for f in found),
                    "mean_ft": float(np.mean([f.distance_ft if f.settled else d for f, d in zip(found, driven)])),
                }
            rows.append(cell)
    return {"seeds": seeds, "rows": rows}


def table(document: dict) -> str:
    lines = [
        f"| paper's condition (mean settling distance) | reconstructed behaviour ({document['seeds']} traces) "
        "| first climb (ft/s²) | first reaches 65 ft/s (ft) | strict: settles at (ft) | lenient: settles at (ft) |",
        "|---|---|---|---|---|---|",
    ]
    for r in document["rows"]:
        cells = [
            ("" if c["settled"] == document["seeds"] else ">= ")
            + f"{c['mean_ft']:.0f}"
            + ("" if c["settled"] == document["seeds"] else f" ({c['settled']}/{document['seeds']} settle)")
            for c in (r["strict"], r["lenient"])
        ]
        lines.append(
            f"| {r['condition']} ({r['paper_ft']:.0f} ft) | {r['scenario']} | {r['first_climb_ftps2']:.2f} "
            f"| {r['arrival_ft']:.0f} | {cells[0]} | {cells[1]} |"
        )
    lines.append("")
    lines.append(
        "Reconstructed, not measured: traces built from the paper's words (lab/experiments/paper_traces.py), "
        "the first climb set to reach 65 ft/s where the paper's mean settling distance lies."
    )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--seeds", type=int, default=100)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    document = reconstruct(args.seeds)
    atomic_write_text(args.out / "table.md", table(document))
    atomic_write_text(args.out / "reconstruction.json", json.dumps(document, indent=2) + "\n")
    for condition, paper in PAPER_FT.items():
        rate = first_climb_for(paper)
        panels = []
        for scenario in SCENARIOS:
            columns = trace(rate, scenario, rng=random_moves(1)[0])  # trace 0 of the table
            strict = settling_point(
                columns["cumulative_distance_ft"], columns["speed_ftps"], columns["lap"], target_ftps=V_STAR
            )
            panels.append(
                (
                    f"reconstructed, {scenario.name}: strict settles at "
                    + (f"{strict.distance_ft:.0f} ft" if strict.settled else "never"),
                    columns,
                    strict.distance_ft,
                )
            )
        plot_runs_grid(
            panels,
            args.out / f"reconstructed_{condition.replace(' ', '_')}.png",
            speed_limit_ftps=LIMIT,
            suptitle=f"Reconstructed from the paper's text ({condition}: first reaches 65 ft/s near {paper:.0f} ft)",
            speed_max_ftps=100.0,
            decision_interval_s=DT_S,
        )
    print(table(document), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
