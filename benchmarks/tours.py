"""How close does `simba plan --optimize` get to the best tour? Per tour problem, formula and seed: plan with
--optimize for the time limit (objective: steps), and compare the first and the final plan's path length and
duration with the straight-line tour lower bound (`tour_bound.py`, brute force over visiting orders, obstacles
and uncertainty ignored); then execute the final plan 5,000 times with the realistic filter and count VIOLATIONs.

Run from the repository root, e.g.
    .venv/bin/python benchmarks/tours.py --seeds 10 --write docs/results/tours/summary.md \
        tests/data/unseen/tours/*.yaml
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from report import machine, page, write  # noqa: E402
from tour_bound import tour_lower_bound  # noqa: E402

from simba_cli.check import monte_carlo  # noqa: E402
from simba_cli.logic import read_problem  # noqa: E402
from simba_cli.planning import plan  # noqa: E402


def length(verification, position) -> float:
    return float(np.linalg.norm(np.diff(verification.means[:, position], axis=0), axis=1).sum())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("problems", nargs="+", type=Path)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--runs", type=int, default=5000)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--write", type=Path)
    args = parser.parse_args()
    lines = [
        "| problem | formula | seeds solved | median length first → final (bound, ratio) | median duration "
        "first → final steps (bound at the speed limit, ratio; at the diagonal speed) | median candidates | "
        "violating plans |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for path in args.problems:
        problem = read_problem(path)
        position = np.asarray(problem.system.position)
        options = problem.planner.model_copy(update={"optimize": True})
        for name, text in problem.formulas.items():
            bound = tour_lower_bound(str(path), name)
            firsts, finals, first_steps, final_steps, candidates, violating = [], [], [], [], [], 0
            for seed in range(args.seeds):
                result = plan(problem, text, seed=seed, options=options, time_limit=args.time_limit)
                if not result.success:
                    print(f"{problem.name} {name} seed {seed}: no plan", flush=True)
                    continue
                first_steps.append(result.cost.first)
                final_steps.append(result.cost.value)
                candidates.append(result.cost.candidates)
                finals.append(length(result.verification, position))
                report = monte_carlo(problem, result, args.runs, np.random.default_rng(seed))
                violating += bool(report.violations)
                print(
                    f"{problem.name} {name} seed {seed}: steps {result.cost.first:g} -> {result.cost.value:g}, "
                    f"length {finals[-1]:.1f} m, {result.cost.candidates} candidates, "
                    f"{len(report.violations)} violations, traces {report.satisfaction:.3f}",
                    flush=True,
                )
                first = plan(problem, text, seed=seed, time_limit=args.time_limit)
                firsts.append(length(first.verification, position) if first.success else float("nan"))
            if not finals:
                lines.append(f"| {problem.name} | {name} | 0 of {args.seeds} | | | | |")
                continue
            lb, steps_lb, axis_lb = bound["length_m"], bound.get("steps"), bound.get("axis_steps")
            med_first, med_final = statistics.median(firsts), statistics.median(finals)
            med_first_steps, med_final_steps = statistics.median(first_steps), statistics.median(final_steps)
            duration = (
                f"{med_first_steps:g} → {med_final_steps:g} ({axis_lb}, {med_final_steps / axis_lb:.2f}x; diagonal "
                f"{steps_lb}, {med_final_steps / steps_lb:.2f}x)"
                if steps_lb
                else f"{med_first_steps:g} → {med_final_steps:g}"
            )
            lines.append(
                f"| {problem.name} | {name} | {len(finals)} of {args.seeds} | {med_first:.1f} → {med_final:.1f} m "
                f"({lb:.1f} m, {med_final / lb:.2f}x) | {duration} | {statistics.median(candidates):g} | "
                f"{violating} |"
            )
            print(lines[-1], flush=True)
    caption = (
        f"{machine()} sba-simba, seeds 0..{args.seeds - 1}, --optimize (cost: steps) for {args.time_limit:g} s in "
        "all; the first plan's length from a run without --optimize on the same seed. Each final plan executed "
        f"{args.runs} times with the realistic filter: 'violating' counts plans with a claimed formula literal "
        "below its threshold beyond sampling error."
    )
    text = page("Tours: --optimize against the straight-line tour lower bound", "tours.py", caption, lines)
    write(args.write, text)
    print(text)


if __name__ == "__main__":
    main()
