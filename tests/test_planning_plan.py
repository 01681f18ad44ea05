"""End-to-end planner tests on the shipped problems, with iteration budgets (no timing) except the one
time-limit test the issue asks for."""

import time
from pathlib import Path

import numpy as np
import pytest

from simba_cli.belief import initial_belief
from simba_cli.planning import PLANNERS, plan, verify_plan
from simba_cli.spec.loader import load_problem
from simba_cli.spec.problem import Atom

PROBLEMS = Path(__file__).resolve().parent.parent / "problems"


@pytest.fixture(scope="module")
def corridor():
    return load_problem(PROBLEMS / "corridor.yaml")


@pytest.fixture(scope="module")
def underwater():
    return load_problem(PROBLEMS / "underwater.yaml")


@pytest.mark.parametrize("seed", range(5))
def test_corridor_is_solved_and_every_plan_passes_the_independent_check(corridor, seed):
    formula = corridor.formula("reach")
    result = plan(corridor, formula, seed=seed, max_iterations=10)
    assert result.success, result.reason
    check = verify_plan(corridor, formula, initial_belief(corridor), result.controls)
    assert check.accepting, check.reason
    assert check.dfa_states == result.verification.dfa_states
    np.testing.assert_array_equal(check.means, result.nominal_states)
    # the plan's own nominal trajectory obeys x' = A x + B u
    A, B = corridor.system.A, corridor.system.B
    X, U = result.nominal_states, result.nominal_controls
    np.testing.assert_allclose(X[1:], X[:-1] @ A.T + U @ B.T, atol=1e-9)


def test_same_seed_and_iteration_budget_give_an_identical_plan(corridor):
    formula = corridor.formula("reach")
    runs = [plan(corridor, formula, seed=3, max_iterations=4) for _ in range(2)]
    a, b = runs
    assert (a.success, a.iterations, a.belief_tree_size, a.guide_tree_size) == \
           (b.success, b.iterations, b.belief_tree_size, b.guide_tree_size)
    assert np.array_equal(a.nominal_controls, b.nominal_controls)
    assert np.array_equal(a.verification.Sigma, b.verification.Sigma)
    c = plan(corridor, formula, seed=4, max_iterations=4)
    assert not (c.belief_tree_size == a.belief_tree_size and np.array_equal(c.nominal_controls, a.nominal_controls))


@pytest.mark.parametrize("planner", PLANNERS)
def test_each_planner_solves_the_corridor(corridor, planner):
    result = plan(corridor, corridor.formula("reach"), planner=planner, seed=0, max_iterations=20)
    assert result.planner == planner
    assert result.success, result.reason
    assert verify_plan(corridor, corridor.formula("reach"), initial_belief(corridor), result.controls).accepting
    if planner == "simba-free":
        assert result.guide_tree_size == 0


def test_verify_plan_rejects_broken_plans(corridor):
    formula = corridor.formula("reach")
    result = plan(corridor, formula, seed=1, max_iterations=10)
    U = result.nominal_controls
    b0 = initial_belief(corridor)
    short = verify_plan(corridor, formula, b0, U[: len(U) // 2])
    assert not short.accepting and "not accepting" in short.reason
    wild = U.copy()
    wild[0] = 5.0
    out = verify_plan(corridor, formula, b0, wild)
    assert not out.accepting and out.failed_step == 0 and "control bounds" in out.reason
    # straight into the wall: the sink, with the failing step named
    push = np.tile([1.0, 0.0], (40, 1))
    push[8:] = 0.0
    crash = verify_plan(corridor, formula, b0, push)
    assert not crash.accepting and crash.failed_step is not None and crash.failed_step > 0


def test_underwater_phi1_visits_the_surface_before_a(underwater):
    result = plan(underwater, underwater.formula("phi1"), seed=0, max_iterations=10)
    assert result.success, result.reason
    symbols = result.verification.symbols
    first_a = next(k for k, s in enumerate(symbols) if Atom("a") in s)
    assert any(Atom("c") in s for s in symbols[:first_a])


def test_no_plan_reports_a_partial_branch(corridor):
    result = plan(corridor, corridor.formula("reach"), seed=0, max_iterations=1,
                  options=corridor.planner.model_copy(update={"search_expansions": 1, "guide_expansions": 1,
                                                              "batch_size": 1, "max_steps": 2}))
    assert not result.success and result.stop == "max_iterations"
    assert result.partial and not result.verification.accepting


def test_time_limit_is_honoured_on_a_hard_formula(underwater):
    # reach a without ever being at the surface: no pruning rules it out, but without surface position
    # fixes the belief never gets tight enough (scenarios.md), so the search runs into its limit
    start = time.perf_counter()
    result = plan(underwater, "G !o & G !c & F a", seed=0, time_limit=2.0)
    elapsed = time.perf_counter() - start
    assert not result.success and result.stop == "time_limit"
    assert elapsed <= 2.2


def test_progress_receives_status_and_trees_export(corridor):
    seen = []
    result = plan(corridor, corridor.formula("reach"), seed=0, max_iterations=10, progress=seen.append)
    assert seen and seen[-1].layer == "iteration" and seen[-1].belief_tree_size == result.belief_tree_size
    trees = result.export_trees()
    assert trees["belief_tree"]["size"] == result.belief_tree_size
    assert len(trees["belief_tree"]["parent"]) == result.belief_tree_size
    assert "guide_path" in trees and result.guide_found
