"""Monte Carlo execution benchmark: time of `monte_carlo` for N runs of a corridor plan, per filter noise.

Plans problems/corridor.yaml (formula `reach`) with the default planner (seed and iteration budget fixed, so
the plan is the same each time), then times the closed-loop simulation (median of --repeats) and prints a
markdown table with the outcome of each run (fraction of satisfying traces, flagged literals), written to
--output. Run from the repository root:
    .venv/bin/python benchmarks/montecarlo.py
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from simba_cli.check import FILTER_NOISE, monte_carlo  # noqa: E402
from simba_cli.planning import plan  # noqa: E402
from simba_cli.problem.loader import load_problem  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, nargs="+", default=[1_000, 10_000, 100_000])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1, help="planner seed")
    parser.add_argument("--output", type=Path, default=ROOT / "benchmarks" / "results" / "montecarlo.md")
    args = parser.parse_args()

    problem = load_problem(ROOT / "problems" / "corridor.yaml")
    result = plan(problem, problem.formula("reach"), seed=args.seed, max_iterations=50)
    if not result.success:
        raise SystemExit(f"the planner found no corridor plan with seed {args.seed}: {result.reason}")
    steps = len(result.nominal_states)
    rows = []
    for filter_noise in FILTER_NOISE:
        for runs in args.runs if filter_noise == "true" else [10_000]:
            times = []
            for repeat in range(args.repeats):
                report = monte_carlo(problem, result, runs, np.random.default_rng(repeat), filter_noise)
                times.append(report.time_s)
            rows.append((filter_noise, runs, statistics.median(times), min(times), report))
            print(f"{filter_noise} N={runs}: {statistics.median(times):.3f} s", flush=True)

    lines = [
        "# Monte Carlo execution of a plan (`simba check --monte-carlo N`)",
        "",
        f"Plan: problems/corridor.yaml, formula `reach` ({result.formula}), planner sba-simba seed "
        f"{args.seed}, {steps} steps, state dimension {problem.system.n}. Time of `monte_carlo` (true system, "
        "Kalman filter, controller of eq. (2), labels, DFA runs), median and best of "
        f"{args.repeats}; outcome of the last repeat.",
        "",
        "| filter noise | runs N | median time (s) | best (s) | runs/s | traces satisfying | flagged literals |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for filter_noise, runs, median, best, report in rows:
        lines.append(
            f"| {filter_noise} | {runs:,} | {median:.3f} | {best:.3f} | {runs / median:,.0f} | "
            f"{report.satisfaction:.4f} | {len(report.violations)} |"
        )
    lines += [
        "",
        f"Machine: {platform.machine()}, {platform.python_version()}, numpy {np.__version__}; "
        f"{time.strftime('%Y-%m-%d')}. Command: `.venv/bin/python benchmarks/montecarlo.py`.",
    ]
    text = "\n".join(lines) + "\n"
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
