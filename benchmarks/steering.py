"""Would a faster steering law cost success? Per problem, formula and seed: plan (sba-simba, first plan, no
--optimize) with the steering look-ahead at a fraction of the largest safe one (`space.safe_lookahead`, up to
L / 5: 0.75 is the default, 1.0 cruises at the largest look-ahead whose straight steered runs keep the state
bounds), and record success, planning time and the plan's duration in steps. A problem whose file sets
`planner.steer_lookahead` is skipped: the default does not apply to it.

Run from the repository root, one process per fraction (their rows are merged by --merge), e.g.
    .venv/bin/python benchmarks/steering.py --fraction 1.0 --seeds 10 --out /tmp/steer-1.0.csv \
        problems/underwater.yaml problems/drone.yaml problems/suite/*.yaml
    .venv/bin/python benchmarks/steering.py --merge /tmp/steer-0.75.csv /tmp/steer-1.0.csv \
        --write docs/results/steering/summary.md
"""

from __future__ import annotations

import argparse
import csv
import os
import statistics
import sys
from collections import defaultdict
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from report import machine, page, write  # noqa: E402

from simba_cli.logic import read_problem  # noqa: E402
from simba_cli.planning import plan  # noqa: E402
from simba_cli.planning.space import safe_lookahead  # noqa: E402

FIELDS = ["problem", "formula", "fraction", "seed", "lookahead", "success", "time_s", "steps"]


def run(args) -> None:
    with open(args.out, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, FIELDS)
        writer.writeheader()
        for path in args.problems:
            problem = read_problem(path)
            if problem.planner.steer_lookahead is not None:
                print(f"{problem.name}: the file sets steer_lookahead; the default law does not apply", flush=True)
                continue
            extent = float(np.max(problem.workspace[:, 1] - problem.workspace[:, 0]))
            lookahead = args.fraction * safe_lookahead(problem, extent / 5.0)
            options = problem.planner.model_copy(update={"steer_lookahead": lookahead})
            for name, text in problem.formulas.items():
                for seed in range(args.seeds):
                    result = plan(problem, text, seed=seed, options=options, time_limit=args.time_limit)
                    row = {
                        "problem": problem.name,
                        "formula": name,
                        "fraction": args.fraction,
                        "seed": seed,
                        "lookahead": f"{lookahead:.6g}",
                        "success": result.success,
                        "time_s": f"{result.stats.time_s:.3f}",
                        "steps": len(result.nominal_controls) if result.success else "",
                    }
                    writer.writerow(row)
                    f.flush()
                    print(row, flush=True)


def merge(args) -> None:
    cells: dict[tuple[str, str], dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    fractions: list[str] = []
    for path in args.merge:
        with open(path, encoding="utf-8") as f:
            for row in csv.DictReader(f):
                cells[row["problem"], row["formula"]][row["fraction"]].append(row)
                if row["fraction"] not in fractions:
                    fractions.append(row["fraction"])
    header = ["problem", "formula"]
    for fr in fractions:
        header += [f"success at {fr}", f"mean time at {fr} (s)", f"median steps at {fr}"]
    lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    for (problem, formula), by in cells.items():
        out = [problem, formula]
        for fr in fractions:
            rows = by.get(fr, [])
            ok = [r for r in rows if r["success"] == "True"]
            steps = [float(r["steps"]) for r in ok]
            out += [
                f"{len(ok)} of {len(rows)}",
                f"{statistics.mean(float(r['time_s']) for r in rows):.2f}" if rows else "",
                f"{statistics.median(steps):g}" if steps else "",
            ]
        lines.append("| " + " | ".join(out) + " |")
    caption = (
        f"{machine()} sba-simba, first plans (no --optimize); failed runs count at the time limit in the mean "
        "time; 'steps' is the plan's duration."
    )
    title = "The steering look-ahead: the default 3/4 of the largest safe one against all of it"
    text = page(title, "steering.py", caption, lines)
    write(args.write, text)
    print(text)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("problems", nargs="*", type=Path)
    parser.add_argument("--fraction", type=float, default=0.75)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--out", type=Path)
    parser.add_argument("--merge", nargs="+", type=Path)
    parser.add_argument("--write", type=Path)
    args = parser.parse_args()
    if args.merge:
        merge(args)
    else:
        run(args)


if __name__ == "__main__":
    main()
