"""A plain-data summary of a problem, for `simba info` (rendered by the CLI, or printed as JSON)."""

from __future__ import annotations

import numpy as np

from simba_cli.problem.compiled import Problem
from simba_cli.problem.shapes import measure


def problem_summary(problem: Problem) -> dict:
    """Dimensions, the (discrete-time) system matrices, regions with their measure, propositions, formulas, gain,
    stability, noise map and initial belief, matrices in full precision."""
    s = problem.system
    d = problem.dim
    return {
        "name": problem.name,
        "description": problem.description,
        "file": problem.path,
        "sha256": problem.sha256,
        "dimensions": {"n": s.n, "m": s.m, "p": s.p, "workspace": d},
        "workspace": problem.workspace.tolist(),
        "dt": s.dt,
        "discretized": s.discretized,
        "notes": list(problem.notes),
        "regions": [
            {"name": r.name, "kind": r.kind, "pieces": len(r.pieces), "area" if d == 2 else "volume": measure(r.pieces)}
            for r in problem.regions.values()
        ],
        "propositions": [
            {"name": p.name, "region": p.region, "probability": p.probability} for p in problem.propositions.values()
        ],
        "formulas": dict(problem.formulas),
        "default_formula": problem.default_formula,
        "system": {"A": s.A.tolist(), "B": s.B.tolist(), "C": s.C.tolist(), "D": s.D.tolist(), "Q": s.Q.tolist()},
        "controller": {
            "source": s.gain_source,
            "K": s.K.tolist(),
            "closed_loop_spectral_radius": s.spectral_radius,
            "fix_overshoot": s.fix_overshoot,
            "execution_judged": problem.needs_execution_check,
        },
        "noise": {
            "default": np.asarray(problem.noise.default).tolist(),
            "rule": problem.noise.rule,
            "gate": problem.noise.gate,
            "budget": problem.noise.budget,
            "regions": [{"region": name, "R": np.asarray(R).tolist()} for name, R in problem.noise.entries],
        },
        "initial_belief": {
            "mean": problem.initial.mean.tolist(),
            "covariance": np.asarray(problem.initial.covariance).tolist(),
            "estimate_covariance": np.asarray(problem.initial.estimate_covariance).tolist(),
        },
        "planner": problem.planner.model_dump(),
    }
