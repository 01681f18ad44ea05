"""Time to build the minimal DFA of the paper's formulas and two stress formulas, over the full alphabet and
over a pruned one (the problem's realizable symbols; for the stress formulas eight disjoint boxes p1..p8 and
an obstacle), next to Spot's translation when Spot is installed. Prints a markdown table.

    .venv/bin/python benchmarks/dfa.py [--repeat N]
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from simba_cli.geometry import realizable_symbols
from simba_cli.logic import build_dfa, parse
from simba_cli.problem.compiled import Proposition, Region
from simba_cli.problem.loader import load_problem
from simba_cli.problem.shapes import box_polytope

ROOT = Path(__file__).resolve().parents[1]
STRESS_AND = " & ".join(f"F p{i}" for i in range(1, 9)) + " & G !o"
STRESS_NEST = "F (p1 & " + " & ".join(f"F (p{i}" for i in range(2, 8)) + " & F p8" + ")" * 7


def stress_problem(base):
    """Eight disjoint 10x10 boxes in a row and an obstacle strip below them."""
    regions = {
        f"p{i}": Region(f"p{i}", (box_polytope(np.array([[10.0 * i, 10.0 * i + 8], [80.0, 90.0]])),))
        for i in range(1, 9)
    }
    regions["o"] = Region("o", (box_polytope(np.array([[0.0, 100.0], [40.0, 50.0]])),))
    props = {n: Proposition(n, n, 0.95) for n in regions}
    return replace(base, regions=regions, propositions=props)


def best_ms(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def spot_ms(text: str, repeat: int):
    try:
        import spot
    except ImportError:
        return None, None
    spot_text = text.replace("X ", "X[!] ")  # our X is strong: Spot's X[!] under from_ltlf

    def run():
        return spot.to_finite(
            spot.translate(spot.from_ltlf(spot.formula(spot_text)), "Buchi", "deterministic", "SBAcc")
        )

    aut = run()
    states = (spot.complete(aut) if not spot.is_complete(aut) else aut).num_states()
    return best_ms(run, repeat), states


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    underwater = load_problem(ROOT / "problems" / "underwater.yaml")
    drone = load_problem(ROOT / "problems" / "drone.yaml")
    cases = [(name, text, underwater) for name, text in underwater.formulas.items()]
    cases += [(name, text, drone) for name, text in drone.formulas.items()]
    stress = stress_problem(underwater)
    cases += [("stress-and", STRESS_AND, stress), ("stress-nested", STRESS_NEST, stress)]
    print(
        "| formula | states (full) | ms (full, 2^AP) | symbols pruned | states (pruned) | ms (pruned) "
        "| Spot states | Spot ms |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name, text, problem in cases:
        f = parse(text)
        full = build_dfa(f)
        symbols = realizable_symbols(problem, full.atoms)
        pruned = build_dfa(f, symbols)
        t_full = best_ms(lambda f=f: build_dfa(f), args.repeat)
        t_pruned = best_ms(lambda f=f, s=symbols: build_dfa(f, s), args.repeat)
        s_ms, s_states = spot_ms(text, args.repeat)
        spot_cols = "n/a | n/a" if s_ms is None else f"{s_states} | {s_ms:.1f}"
        print(
            f"| {name} | {full.num_states} | {t_full:.1f} | {len(full.alphabet)} -> {len(pruned.alphabet)} "
            f"| {pruned.num_states} | {t_pruned:.1f} | {spot_cols} |"
        )
    print()
    print(
        "Times are medians of build_dfa (parse excluded; the pruned column excludes computing the realizable "
        "symbols, done once per problem). Spot: from_ltlf + translate(Buchi, deterministic, SBAcc) + "
        "to_finite, states counted after completion."
    )


if __name__ == "__main__":
    main()
