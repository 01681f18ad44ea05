"""Belief steps per second on the underwater problem: propagation (eq. (6)-(8)) under the default (gated) noise
rule plus the chance-constraint bounds of every proposition, for the ways a planner can call the belief layer,
next to the same covariance recursion written with filterpy's KalmanFilter per step; a start inside the
good-measurement region (where the gated rule weighs every step) and the paper's rule; and the label cost
alone on the 32-control batch's beliefs: single half-space bounds (the bound before the pairwise one),
`bounds` (pairs only where they can change a label) and pairs everywhere. A second table repeats the filterpy
loop and the batches on the drone problem (3D boxes, where the pairwise outside bound is active at many
steps).

Run:  OMP_NUM_THREADS=1 .venv/bin/python benchmarks/belief.py [--write benchmarks/results/belief.md]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from simba_cli.belief import (  # noqa: E402
    belief_model,
    bounds,
    holds,
    initial_belief,
    noise_at,
    outside_pairwise,
    piece_bounds,
    propagate,
    propagate_batch,
    region_bounds,
    step,
    violation_probabilities,
)
from simba_cli.problem.loader import load_problem  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def span(run, steps_per_call: int, min_time: float) -> tuple[float, float]:
    """Belief steps per wall-clock second and per CPU second of `run`, repeated for at least min_time s.
    The CPU rate is the one-core figure on a shared machine: with one BLAS thread the process uses one core,
    and the CPU clock does not count time spent waiting for it."""
    calls, start, cpu = 0, time.perf_counter(), time.process_time()
    while (elapsed := time.perf_counter() - start) < min_time or calls == 0:
        run()
        calls += 1
    return calls * steps_per_call / elapsed, calls * steps_per_call / (time.process_time() - cpu)


def rates(variants: list[tuple[str, object, int]], min_time: float, rounds: int) -> list[tuple[str, tuple]]:
    """(name, (wall rate, CPU rate, ratio)) per variant: the best rates over `rounds` rounds of min_time / rounds
    s each, and the CPU rate over the first variant's (the filterpy reference) in the same round, median over
    rounds, after one warm-up call of each. Each round measures every variant in turn, so a shared machine
    whose speed drifts moves the reference and the variants together instead of biasing the ratio of
    whichever ran in a slow spell."""
    for _, run, _ in variants:
        run()
    measured = np.array([[span(run, steps, min_time / rounds) for _, run, steps in variants] for _ in range(rounds)])
    best = measured.max(axis=0)
    ratio = np.median(measured[:, :, 1] / measured[:, :1, 1], axis=0)
    return [(name, (wall, cpu, r)) for (name, _, _), (wall, cpu), r in zip(variants, best, ratio, strict=True)]


def filterpy_loop(model, b0, control, steps: int):
    """The covariance recursion of `steps` held-control steps written with filterpy's KalmanFilter."""

    def run():
        from filterpy.kalman import KalmanFilter

        kf = KalmanFilter(dim_x=model.n, dim_z=model.p)
        kf.F, kf.H, kf.Q, kf.P = model.dynamics.A, model.dynamics.C, model.dynamics.Q, b0.Sigma.copy()
        Lam, F, x = b0.Lambda.copy(), model.dynamics.F, b0.mean.copy()
        z = np.zeros(model.p)
        for _ in range(steps):
            x = model.dynamics.A @ x + model.dynamics.B @ control
            kf.predict()
            prior = kf.P
            kf.update(z, R=noise_at(model, x[model.position]))
            Lam = F @ Lam @ F.T + kf.K @ model.dynamics.C @ prior

    return run


def table(results: list[tuple[str, tuple[float, float, float]]]) -> list[str]:
    """Markdown rows: best rates and the median per-round ratio to the first (filterpy) row's CPU rate."""
    return [
        "| variant | belief steps / s (wall) | belief steps / CPU s | vs filterpy (CPU, median of rounds) |",
        "|---|---:|---:|---:|",
        *(f"| {name} | {wall:,.0f} | {cpu:,.0f} | {ratio:.1f}x |" for name, (wall, cpu, ratio) in results),
    ]


def describe(name: str, model, steps: int) -> str:
    return (
        f"{name} problem: n = {model.n}, p = {model.p}, {len(model.propositions)} propositions over "
        f"{len(model.regions.piece_starts)} convex pieces ({len(model.regions.b)} half-spaces), {steps} steps "
        "per control"
    )


def main(argv: list[str] | None = None) -> str:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20, help="steps per control (an extension's duration)")
    parser.add_argument("--time", type=float, default=3.0, help="seconds measured per variant, over all rounds")
    parser.add_argument("--rounds", type=int, default=5, help="rounds, each measuring every variant in turn")
    parser.add_argument("--write", type=Path, help="also write the table to this markdown file")
    args = parser.parse_args(argv)

    problem = load_problem(ROOT / "problems" / "underwater.yaml")
    model = belief_model(problem)
    b0 = initial_belief(problem)
    rng = np.random.default_rng(0)
    steps = args.steps
    control = rng.uniform(-1, 1, size=2)
    controls = {k: rng.uniform(-1, 1, size=(k, 1, 2)).repeat(steps, axis=1) for k in (32, 256)}

    def per_step_loop():
        belief = b0
        for _ in range(steps):
            belief = step(model, belief, control)
            holds(model, *bounds(model, belief.mean, belief.covariance))

    def single_call():
        propagate(model, b0, control, steps=steps)

    paper = belief_model(problem.with_noise_rule("paper"))
    surface = dataclasses.replace(b0, mean=np.array([60.0, -60.0, 0.0, 0.0]))
    batch = propagate_batch(model, b0, controls[32])
    means, covariances = batch.means, batch.covariances

    def single_bounds():
        p_in, p_out = region_bounds(model, *piece_bounds(model, violation_probabilities(model, means, covariances)))
        holds(model, p_in, p_out)

    variants = [
        (
            "filterpy KalmanFilter predict/update per step (covariances only, no labels)",
            filterpy_loop(model, b0, control, steps),
            1,
        ),
        ("per-step loop: `step` + `bounds` each step", per_step_loop, 1),
        ("`propagate`, one held control (batched over steps)", single_call, 1),
        ("`propagate_batch`, 32 controls", lambda: propagate_batch(model, b0, controls[32]), 32),
        ("`propagate_batch`, 256 controls", lambda: propagate_batch(model, b0, controls[256]), 256),
        (
            "`propagate_batch`, 32 controls, start in the surface region c (every step weighed)",
            lambda: propagate_batch(model, surface, controls[32]),
            32,
        ),
        ("`propagate_batch`, 32 controls, paper's noise rule", lambda: propagate_batch(paper, b0, controls[32]), 32),
        ("labels only (32 x 20 beliefs): single half-space bounds", single_bounds, 32),
        (
            "labels only (32 x 20 beliefs): `bounds`, pairs where they can change a label",
            lambda: holds(model, *bounds(model, means, covariances)),
            32,
        ),
        (
            "labels only (32 x 20 beliefs): pairwise outside bound everywhere",
            lambda: outside_pairwise(model, means, covariances),
            32,
        ),
    ]
    results = rates([(name, run, steps * k) for name, run, k in variants], args.time, args.rounds)

    drone = load_problem(ROOT / "problems" / "drone.yaml")
    drone_model = belief_model(drone)
    d0 = initial_belief(drone)
    drone_control = rng.uniform(-1, 1, size=drone_model.m)
    drone_controls = {k: rng.uniform(-1, 1, size=(k, 1, drone_model.m)).repeat(steps, axis=1) for k in (32, 256)}
    drone_paper = belief_model(drone.with_noise_rule("paper"))
    above = dataclasses.replace(d0, mean=np.array([50.0, 50.0, 15.0, 0.0, 0.0, 0.0]))
    drone_variants = [
        (
            "filterpy KalmanFilter predict/update per step (covariances only, no labels)",
            filterpy_loop(drone_model, d0, drone_control, steps),
            1,
        ),
        ("`propagate_batch`, 32 controls", lambda: propagate_batch(drone_model, d0, drone_controls[32]), 32),
        ("`propagate_batch`, 256 controls", lambda: propagate_batch(drone_model, d0, drone_controls[256]), 256),
        (
            "`propagate_batch`, 32 controls, start in the GPS layer c (every step weighed)",
            lambda: propagate_batch(drone_model, above, drone_controls[32]),
            32,
        ),
        (
            "`propagate_batch`, 32 controls, paper's noise rule",
            lambda: propagate_batch(drone_paper, d0, drone_controls[32]),
            32,
        ),
    ]
    drone_results = rates([(name, run, steps * k) for name, run, k in drone_variants], args.time, args.rounds)
    lines = [
        f"{describe('Underwater', model, steps)}; {platform.python_implementation()} {platform.python_version()}, "
        f"numpy {np.__version__}, OMP_NUM_THREADS={os.environ['OMP_NUM_THREADS']}, load average "
        f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores. {args.rounds} rounds, each measuring every variant "
        f"for {args.time / args.rounds:.2g} s in turn; rates are the best round's, ratios the median of the rounds' "
        "ratios to the filterpy row of the same round.",
        "",
        *table(results),
        "",
        f"{describe('Drone', drone_model, steps)}, random controls from the start belief.",
        "",
        *table(drone_results),
    ]
    text = "\n".join(lines)
    print(text)
    if args.write:
        command = "OMP_NUM_THREADS=1 .venv/bin/python benchmarks/belief.py " + " ".join(sys.argv[1:])
        args.write.parent.mkdir(parents=True, exist_ok=True)
        args.write.write_text(f"# Belief layer throughput\n\nCommand: `{command.strip()}`\n\n{text}\n")
    return text


if __name__ == "__main__":
    main()
