"""Planner benchmark: each planner on underwater phi1..phi5 and drone phi6, a few seeds, a time limit.

Prints a markdown table (success rate, mean time to solution with its standard error, failed runs counted
at the limit as in the paper's Table I, mean iterations and tree sizes) and writes it to --output.
Run from the repository root, e.g.
    .venv/bin/python benchmarks/planner.py --planners sba-simba --cases underwater:phi1 underwater:phi2 \
        --seeds 3 --time-limit 60
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from simba_cli.planning import PLANNERS, plan  # noqa: E402
from simba_cli.problem.loader import load_problem  # noqa: E402

CASES = ["underwater:phi1", "underwater:phi2", "underwater:phi3", "underwater:phi4", "underwater:phi5",
         "drone:phi6"]


def run_case(problem, formula_name: str, planner: str, seeds: int, time_limit: float) -> dict:
    times, successes, iterations, sizes, guides = [], 0, [], [], 0
    for seed in range(seeds):
        result = plan(problem, problem.formula(formula_name), planner=planner, seed=seed, time_limit=time_limit)
        successes += result.success
        times.append(result.time_s if result.success else time_limit)
        iterations.append(result.iterations)
        sizes.append(result.belief_tree_size)
        guides += result.guide_found
        print(f"  {problem.name}:{formula_name} {planner} seed {seed}: success={result.success} "
              f"time={result.time_s:.2f}s iterations={result.iterations} tree={result.belief_tree_size} "
              f"guide={result.guide_tree_size}/{result.guide_found}", file=sys.stderr, flush=True)
    t = np.array(times)
    se = t.std(ddof=1) / np.sqrt(len(t)) if len(t) > 1 else 0.0
    return {"success": 100.0 * successes / seeds, "time": t.mean(), "se": se, "iterations": np.mean(iterations),
            "tree": np.mean(sizes), "guides": guides}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--planners", nargs="+", default=list(PLANNERS), choices=PLANNERS)
    parser.add_argument("--cases", nargs="+", default=CASES, help="problem:formula pairs")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--output", type=Path, default=ROOT / "benchmarks" / "results" / "planner.md")
    args = parser.parse_args(argv)
    problems = {}
    lines = [f"Planner benchmark: {args.seeds} seeds (0..{args.seeds - 1}) per cell, time limit {args.time_limit:g} s, "
             f"failed runs counted at the limit; mean ± standard error.",
             f"Machine: {platform.machine()}, Python {platform.python_version()}, one process; "
             f"run on {time.strftime('%Y-%m-%d')}.",
             f"Command: `.venv/bin/python benchmarks/planner.py --planners {' '.join(args.planners)} "
             f"--cases {' '.join(args.cases)} --seeds {args.seeds} --time-limit {args.time_limit:g}`", "",
             "| case | planner | success | time (s) | iterations | belief tree | guides found |",
             "|---|---|---|---|---|---|---|"]
    for case in args.cases:
        name, formula = case.split(":")
        if name not in problems:
            problems[name] = load_problem(ROOT / "problems" / f"{name}.yaml")
        for planner in args.planners:
            r = run_case(problems[name], formula, planner, args.seeds, args.time_limit)
            lines.append(f"| {case} | {planner} | {r['success']:.0f} % | {r['time']:.1f} ± {r['se']:.1f} | "
                         f"{r['iterations']:.1f} | {r['tree']:.0f} | {r['guides']}/{args.seeds} |")
            print(lines[-1], flush=True)
    text = "\n".join(lines) + "\n"
    print(text)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
