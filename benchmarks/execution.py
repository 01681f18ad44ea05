"""Do plans hold when the robot runs them? Every shipped problem and formula, a few seeds, under both noise
rules: plan with the defaults (sba-simba), then execute each plan by Monte Carlo with the realistic filter
(R of the measurement received) and report the worst claimed formula literal, the VIOLATIONs, the fraction
of runs whose whole trace satisfies the formula, and the planning time.

Run from the repository root, e.g.
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/execution.py --seeds 3 --runs 5000 \
        --write benchmarks/results/execution.md
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from simba_cli.check import monte_carlo  # noqa: E402
from simba_cli.planning import plan  # noqa: E402
from simba_cli.problem import load_problem  # noqa: E402

PROBLEMS = (
    "corridor",
    "underwater",
    "drone",
    *(f"suite/{path.stem}" for path in sorted((ROOT / "problems" / "suite").glob("*.yaml"))),
)
RULES = ("paper", "gated")


def run_one(problem, formula: str, seed: int, runs: int, time_limit: float) -> dict:
    """Plan once and, with a plan, execute it `runs` times (seeded by the plan's seed)."""
    result = plan(problem, problem.formula(formula), seed=seed, time_limit=time_limit)
    row = {"success": result.success, "time": result.stats.time_s}
    if not result.success:
        return row
    mc = monte_carlo(problem, result, runs, np.random.default_rng(seed))
    read = [c for c in mc.literals if c.in_formula]
    worst = min(read, key=lambda c: c.probability - c.threshold)
    row.update(
        worst=worst,
        violations=len(mc.violations),
        satisfaction=mc.satisfaction,
        risk=float(result.verification.risk[-1]),
    )
    return row


def cell(row: dict) -> str:
    if not row["success"]:
        return "no plan"
    w = row["worst"]
    mark = f", **{row['violations']} VIOLATIONS**" if row["violations"] else ""
    return f"{w.atom} {w.probability:.3f} (of {w.threshold:g}){mark}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--runs", type=int, default=5000)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument(
        "--problems",
        nargs="*",
        default=list(PROBLEMS),
        help="names under problems/ without .yaml (default: every shipped problem)",
    )
    parser.add_argument("--write", type=Path, default=None)
    args = parser.parse_args()
    lines = [
        "# Plans executed by Monte Carlo, paper rule beside the gated rule",
        "",
        f"Command: `OMP_NUM_THREADS=1 .venv/bin/python benchmarks/execution.py --seeds {args.seeds} --runs "
        f"{args.runs} --time-limit {args.time_limit:g}"
        + ("" if args.problems == list(PROBLEMS) else f" --problems {' '.join(args.problems)}")
        + f"`, on {platform.node() or 'this machine'} "
        f"({os.cpu_count()} cores, Python {platform.python_version()}). sba-simba with each problem's defaults, "
        f"seeds 0..{args.seeds - 1}; each plan executed {args.runs} times with the realistic filter (R of the "
        "measurement received). A cell is the worst claimed formula literal over the plan's steps: its "
        "empirical probability (of its threshold), and the number of literals whose 99 % interval lies "
        "below the threshold (VIOLATIONS). `traces` is the mean fraction of runs whose whole trace "
        "satisfies the formula; `time` the mean planning time of the seeds that found a plan.",
        "",
        "| problem | formula | rule | " + " | ".join(f"seed {s}" for s in range(args.seeds)) + " | traces | time |",
        "|---|---|---|" + "---|" * args.seeds + "---:|---:|",
    ]
    for name in args.problems:
        base = load_problem(ROOT / "problems" / f"{name}.yaml")
        for formula in base.formulas:
            for rule in RULES:
                problem = base.with_noise_rule(rule)
                rows = [run_one(problem, formula, seed, args.runs, args.time_limit) for seed in range(args.seeds)]
                found = [r for r in rows if r["success"]]
                traces = f"{np.mean([r['satisfaction'] for r in found]):.3f}" if found else "-"
                time = f"{np.mean([r['time'] for r in found]):.2f} s" if found else "-"
                line = (
                    f"| {name} | {formula} | {rule} | " + " | ".join(cell(r) for r in rows) + f" | {traces} | {time} |"
                )
                print(line, flush=True)
                lines.append(line)
    text = "\n".join(lines) + "\n"
    if args.write is not None:
        args.write.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
