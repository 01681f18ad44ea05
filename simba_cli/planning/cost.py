"""What `simba plan --optimize` lowers: the objectives a verified plan is measured by (docs/optimize.md)."""

from __future__ import annotations

import numpy as np

from simba_cli.check.verify import Verification
from simba_cli.errors import PlanningError

COSTS = ("steps", "length", "effort", "risk")
"""The objectives: plan duration in steps (default), nominal path length, control effort sum ||u_k||^2, and
the gated rule's risk charged by the plan's end."""


def plan_cost(verification: Verification, position, cost: str) -> float:
    """The objective `cost` (one of COSTS) of a verified plan."""
    if cost == "steps":
        return float(len(verification.controls))
    if cost == "length":
        return float(np.linalg.norm(np.diff(verification.means[:, position], axis=0), axis=1).sum())
    if cost == "effort":
        return float(np.square(verification.controls).sum())
    if cost == "risk":
        return float(verification.risk[-1])
    raise PlanningError(f"unknown cost {cost!r}: use one of {', '.join(COSTS)}")


NAMES = {"steps": "steps", "length": "path length", "effort": "control effort", "risk": "risk"}


def cost_text(curve) -> str:
    """'cost 326 steps (first plan 541; 13 improvements, 49 candidates checked, the last at 4.2 s)' for a
    `planner.CostCurve`."""
    shown = f"cost {curve.value:.4g} {NAMES[curve.objective]}"
    if not curve.candidates:
        return shown
    return (
        f"{shown} (first plan {curve.first:.4g}; {len(curve.history) - 1} improvements, {curve.candidates} "
        f"candidates checked, the last at {curve.history[-1][0]:.1f} s)"
    )
