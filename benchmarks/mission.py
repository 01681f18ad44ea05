"""How tight is the certified mission bound, what does it cost, and what does `--mission P` buy?

For each problem, formula and seed: plan with the defaults (sba-simba), certify the plan's mission bound, and
execute it 5,000 times with the realistic filter (R of the measurement received) and with the theorem's
execution model (unplanned fixes degraded, `--filter-noise plan`); then plan again with a mission target and
execute that plan too. The table shows each bound beside both Monte Carlo fractions, flags a bound above a
fraction's upper 99 % Clopper-Pearson limit (which would contradict it beyond sampling error), the ratio of the
certified to the realistic failure, the bound's share of the planning time, and the target's planning time.

Run from the repository root, e.g.
    .venv/bin/python benchmarks/mission.py --seeds 3 --target 0.9 --write docs/results/mission/summary.md \
        problems/underwater.yaml problems/drone.yaml
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from report import machine, page, write  # noqa: E402

from simba_cli.check import mission_bound, monte_carlo  # noqa: E402
from simba_cli.logic import read_problem  # noqa: E402
from simba_cli.planning import plan  # noqa: E402


def executed(problem, result, runs: int, seed: int) -> tuple[str, bool, float]:
    """The fractions of runs satisfying the formula, realistic / theorem's model (as "0.841 / 0.841"), whether the
    bound is above either beyond sampling error, and the realistic fraction."""
    real = monte_carlo(problem, result, runs, np.random.default_rng(seed), "true")
    model = monte_carlo(problem, result, runs, np.random.default_rng(seed + 1), "plan")
    above = min(real.satisfied_interval[1], model.satisfied_interval[1]) < result.mission.probability
    return f"{real.satisfaction:.3f} / {model.satisfaction:.3f}", above, real.satisfaction


def document(args, rows: list[str], above_any: int) -> str:
    """The markdown of the table so far."""
    caption = (
        f"{machine(numpy=True)} {args.runs} runs per Monte Carlo; 'above' marks a bound above a Monte Carlo "
        f"fraction's upper 99 % limit (found: {above_any}). 'ratio': certified over realistic failure. 'bound time': "
        "computing the bound once, against the plan's planning time."
    )
    return page("The certified mission bound against Monte Carlo", "mission.py", caption, rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("problems", nargs="+", type=Path)
    parser.add_argument("--seeds", type=int, default=3, help="seeds first-seed .. first-seed + seeds - 1")
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--runs", type=int, default=5000)
    parser.add_argument("--target", type=float, default=0.9)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--write", type=Path)
    args = parser.parse_args()
    rows = [
        "| problem | formula | seed | steps | bound (Boole) | MC realistic / model | ratio | bound time | "
        f"--mission {args.target:g}: time, bound | its MC realistic / model |",
        "| --- | --- | ---: | ---: | --- | --- | ---: | ---: | --- | --- |",
    ]
    above_any = 0
    for path in args.problems:
        problem = read_problem(path)
        for name, text in problem.formulas.items():
            for seed in range(args.first_seed, args.first_seed + args.seeds):
                first = plan(problem, text, seed=seed, time_limit=args.time_limit)
                if not first.success:
                    rows.append(f"| {problem.name} | {name} | {seed} | no plan in {args.time_limit:g} s | | | | | | |")
                    continue
                start = time.perf_counter()
                mission_bound(problem, text, first.verification)
                cost = time.perf_counter() - start
                shown, above, real = executed(problem, first, args.runs, seed)
                above_any += above
                ratio = (1.0 - first.mission.probability) / max(1.0 - real, 1.0 / args.runs)
                target = plan(problem, text, seed=seed, time_limit=args.time_limit, mission=args.target)
                if target.verification is not None and target.mission is not None:
                    second, above2, _ = executed(problem, target, args.runs, seed)
                    above_any += above2
                    met = "" if target.success else " (unmet)"
                    planned = f"{target.stats.time_s:.1f} s, {target.mission.probability:.3f}{met}"
                    second += " **above**" if above2 else ""
                else:
                    planned, second = f"{target.stats.time_s:.1f} s, no plan", ""
                rows.append(
                    f"| {problem.name} | {name} | {seed} | {len(first.verification.controls)} | "
                    f"{first.mission.probability:.3f} ({first.mission.boole_probability:.3f}) | "
                    f"{shown}{' **above**' if above else ''} | {ratio:.2f} | "
                    f"{cost * 1000:.0f} ms of {first.stats.time_s:.2f} s | {planned} | {second} |"
                )
                print(rows[-1], flush=True)
                write(args.write, document(args, rows, above_any))
    text = document(args, rows, above_any)
    write(args.write, text)
    print(text)


if __name__ == "__main__":
    main()
