"""What does the certified mission bound cost? Per problem, formula and seed: plan with the defaults (sba-simba,
which certifies its plan's bound as part of the run), then time `check.mission_bound` on the found plan alone
(the fastest of three calls, the planner's own belief model as `plan` passes it) against the run's planning
time.

Run from the repository root, e.g.
    .venv/bin/python benchmarks/mission_cost.py --seeds 3 --write docs/results/mission/cost.md \
        problems/underwater.yaml problems/drone.yaml problems/corridor.yaml problems/suite/*.yaml
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from report import machine, page, write  # noqa: E402

from simba_cli.belief import belief_model  # noqa: E402
from simba_cli.check import mission_bound  # noqa: E402
from simba_cli.logic import read_problem  # noqa: E402
from simba_cli.planning import plan  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("problems", nargs="+", type=Path)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--write", type=Path)
    args = parser.parse_args()
    rows = [
        "| problem | formula | plans | median steps | median bound time (ms) | median planning time (s) | "
        "median share | largest share |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    shares_all: list[float] = []
    for path in args.problems:
        problem = read_problem(path)
        model = belief_model(problem)
        for name, text in problem.formulas.items():
            steps, costs, times, shares = [], [], [], []
            for seed in range(args.seeds):
                result = plan(problem, text, seed=seed, time_limit=args.time_limit)
                if not result.success:
                    continue
                best = np.inf
                for _ in range(3):
                    start = time.perf_counter()
                    mission_bound(problem, text, result.verification, model)
                    best = min(best, time.perf_counter() - start)
                steps.append(len(result.verification.controls))
                costs.append(best)
                times.append(result.stats.time_s)
                shares.append(best / result.stats.time_s)
            shares_all += shares
            if not shares:
                rows.append(f"| {problem.name} | {name} | 0 | | | | | |")
                continue
            rows.append(
                f"| {problem.name} | {name} | {len(shares)} | {statistics.median(steps):g} | "
                f"{statistics.median(costs) * 1000:.1f} | {statistics.median(times):.2f} | "
                f"{statistics.median(shares):.1%} | {max(shares):.1%} |"
            )
            print(rows[-1], flush=True)
    summary = (
        f"Over all {len(shares_all)} plans: median share {statistics.median(shares_all):.1%}, largest "
        f"{max(shares_all):.1%}."
        if shares_all
        else "No plan found."
    )
    caption = (
        f"{machine(numpy=True)} sba-simba, seeds 0..{args.seeds - 1}; the planning time includes the bound, which "
        "`plan` certifies once per found plan; 'share' is the bound's time over the planning time."
    )
    text = page("The mission bound's cost against the planning time", "mission_cost.py", caption, [*rows, "", summary])
    write(args.write, text)
    print(text)


if __name__ == "__main__":
    main()
