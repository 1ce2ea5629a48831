"""Re-draw committed comparisons' ``traffic.png`` from their ``sweep.json`` alone (results/ commits no run folders).

``icarus compare CONFIG --reanalyse DIR`` re-measures everything but needs each run's ``evaluations.npz``;
the traffic figure needs only the held-out laps' traffic and lap times, which ``sweep.json`` keeps::

    python -m tools.redraw_traffic results/compare_street results/compare_accel_v1 ...
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from lab.measure.evaluation import plot_traffic, traffic_summary
from lab.measure.plots import lap_times_by_traffic
from lab.run.sweep import read_results


def redraw(folder: Path) -> Path | None:
    """``folder/traffic.png`` as ``icarus compare`` draws it now; None for a comparison on fixed traffic."""
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    results = read_results(folder)
    reference = [t for r in results if r.group == summary["reference"] for t in r.final_traffic]
    traffic = traffic_summary(reference)
    if traffic is None:
        return None
    title = f"{summary['name']}: held-out laps' traffic"
    return plot_traffic(traffic, folder / "traffic.png", title=title, laps=lap_times_by_traffic(results))


def main(argv: list[str]) -> int:
    for name in argv:
        written = redraw(Path(name))
        print(f"{name}: {'wrote ' + str(written) if written else 'fixed traffic, no traffic.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
