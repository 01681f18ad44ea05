"""Problems written from docs/problem-format.md alone after the planner's defaults were settled (an orchard
robot with position fixes in one lane and at a base; a 3D single integrator in a mine shaft): planned with
the defaults, every plan must hold when executed (no VIOLATION in the realistic Monte Carlo)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import ROOT

from simba_cli.check import monte_carlo
from simba_cli.planning import plan
from simba_cli.problem import load_problem

UNSEEN = ROOT / "tests" / "data" / "unseen"


@pytest.mark.parametrize("name, formula", [("orchard", "deliver"), ("orchard", "inspect"), ("shaft", "reach"),
                                           ("shaft", "via")])
def test_plans_on_unseen_problems_hold_in_execution(name, formula):
    problem = load_problem(UNSEEN / f"{name}.yaml")
    result = plan(problem, problem.formula(formula), seed=0, max_iterations=40)
    assert result.success, result.reason
    report = monte_carlo(problem, result, 2000, np.random.default_rng(0))
    assert not report.violations
    assert report.satisfaction > 0.8
