"""End-to-end planner tests on the shipped problems, with iteration budgets (no timing); the time-limit
tests check why a run stopped, never how long it took."""

from dataclasses import replace

import numpy as np
import pytest
import yaml
from helpers import DATA

from simba_cli.belief import Belief, initial_belief
from simba_cli.check import verify_plan
from simba_cli.io.plan import control_segments, expand_controls
from simba_cli.planning import PLANNERS, plan
from simba_cli.problem.compiled import Atom


def replayed(problem, result):
    """The plan's per-step controls through the plan file's run-length segments and back."""
    return expand_controls(control_segments(result.nominal_controls), problem.system.m)


@pytest.mark.parametrize("seed", range(5))
def test_corridor_is_solved_and_every_plan_passes_the_independent_check(corridor, seed):
    formula = corridor.formula("reach")
    result = plan(corridor, formula, seed=seed, max_iterations=10)
    assert result.success, result.reason
    controls = replayed(corridor, result)
    np.testing.assert_array_equal(controls, result.nominal_controls)
    check = verify_plan(corridor, formula, controls)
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
    assert (a.success, a.stats.iterations, a.stats.belief_tree_size, a.stats.guide_tree_size) == (
        b.success,
        b.stats.iterations,
        b.stats.belief_tree_size,
        b.stats.guide_tree_size,
    )
    assert np.array_equal(a.nominal_controls, b.nominal_controls)
    assert np.array_equal(a.verification.Sigma, b.verification.Sigma)
    c = plan(corridor, formula, seed=4, max_iterations=4)
    assert not (
        c.stats.belief_tree_size == a.stats.belief_tree_size and np.array_equal(c.nominal_controls, a.nominal_controls)
    )


@pytest.mark.parametrize("planner", PLANNERS)
def test_each_planner_solves_the_corridor(corridor, planner):
    result = plan(corridor, corridor.formula("reach"), planner=planner, seed=0, max_iterations=20)
    assert result.planner == planner
    assert result.success, result.reason
    assert verify_plan(corridor, corridor.formula("reach"), replayed(corridor, result)).accepting
    if planner == "simba-free":
        assert result.stats.guide_tree_size == 0


def test_verify_plan_rejects_broken_plans(corridor):
    formula = corridor.formula("reach")
    result = plan(corridor, formula, seed=1, max_iterations=10)
    U = result.nominal_controls
    b0 = initial_belief(corridor)
    short = verify_plan(corridor, formula, U[: len(U) // 2], b0)
    assert not short.accepting and "not accepting" in short.reason
    wild = U.copy()
    wild[0] = 5.0
    out = verify_plan(corridor, formula, wild, b0)
    assert not out.accepting and out.failed_step == 0 and "control bounds" in out.reason
    # full thrust for 8 steps: the velocity leaves its bound (|v| <= 2) at step 5, and that step is named
    push = np.tile([1.0, 0.0], (40, 1))
    push[8:] = 0.0
    fast = verify_plan(corridor, formula, push)
    assert not fast.accepting and fast.failed_step == 5 and "state bounds" in fast.reason
    # 4 steps reach |v| = 2 exactly (allowed); then straight into the wall: the sink, with the failing step
    push[4:] = 0.0
    crash = verify_plan(corridor, formula, push)
    assert not crash.accepting and "rejecting sink" in crash.reason
    x_wall = crash.means[crash.failed_step, 0]
    assert 4 < crash.failed_step < 9 and 7 < x_wall <= 9


def test_verify_plan_defaults_to_the_problem_s_initial_belief(corridor):
    """The initial belief is optional (the problem's b0); another start gives another, re-propagated run."""
    formula = corridor.formula("reach")
    U = plan(corridor, formula, seed=1, max_iterations=10).nominal_controls
    b0 = initial_belief(corridor)
    default, explicit = verify_plan(corridor, formula, U), verify_plan(corridor, formula, U, b0)
    assert default.accepting and explicit.accepting
    np.testing.assert_array_equal(default.means, explicit.means)
    np.testing.assert_array_equal(default.Sigma, explicit.Sigma)
    moved = Belief(b0.mean + np.array([0.5, 0.0, 0.0, 0.0]), b0.Sigma, b0.Lambda)
    other = verify_plan(corridor, formula, U, moved)
    np.testing.assert_allclose(other.means[:, 0] - default.means[:, 0], 0.5, atol=1e-9)
    # the controls are per step: a flat array is read as N x m
    flat = verify_plan(corridor, formula, U.ravel())
    np.testing.assert_array_equal(flat.controls, U)


def test_underwater_phi1_visits_the_surface_before_a(underwater):
    result = plan(underwater, underwater.formula("phi1"), seed=0, max_iterations=40)
    assert result.success, result.reason
    symbols = result.verification.symbols
    first_a = next(k for k, s in enumerate(symbols) if Atom("a") in s)
    assert any(Atom("c") in s for s in symbols[:first_a])


def test_no_plan_reports_a_partial_branch(corridor):
    result = plan(
        corridor,
        corridor.formula("reach"),
        seed=0,
        max_iterations=1,
        options=corridor.planner.model_copy(
            update={"search_expansions": 1, "guide_expansions": 1, "batch_size": 1, "max_steps": 2}
        ),
    )
    assert not result.success and result.stop == "max_iterations"
    assert result.partial and not result.verification.accepting
    assert result.written(partial=True) and not result.written(partial=False)  # a partial plan only when asked


def test_time_limit_is_honoured_on_a_hard_formula(underwater):
    # reach a without ever being at the surface: no pruning rules it out, but without surface position
    # fixes the belief never gets tight enough (scenarios.md), so the search runs into its limit. What is
    # checked is why the run stopped, not how long it took (no wall-clock assert: the suite runs on loaded
    # machines).
    result = plan(underwater, "G !o & G !c & F a", seed=0, time_limit=1.0)
    assert not result.success and result.stop == "time_limit"
    assert result.reason == "no plan within the time limit of 1 s"
    assert result.stats.iterations >= 1 and result.stats.task_plan


def test_an_explicit_time_limit_stops_an_iteration_budget(underwater):
    """With max_iterations the layers get expansion budgets, but an explicit time_limit still ends the run
    and the result says it stopped by time (the formula above has no plan; the budget is never reached)."""
    budget = 10**9
    result = plan(underwater, "G !o & G !c & F a", seed=0, max_iterations=budget, time_limit=0.5)
    assert not result.success and result.stop == "time_limit" and result.stats.iterations < budget
    assert result.reason == "no plan within the time limit of 0.5 s"


def test_progress_receives_status_and_trees_export(corridor):
    seen = []
    result = plan(corridor, corridor.formula("reach"), seed=0, max_iterations=10, progress=seen.append)
    assert seen and seen[-1].layer == "iteration" and seen[-1].belief_tree_size == result.stats.belief_tree_size
    trees = result.export_trees()
    assert trees["belief_tree"]["size"] == result.stats.belief_tree_size
    assert len(trees["belief_tree"]["parent"]) == result.stats.belief_tree_size
    assert "guide_path" in trees and result.stats.guide_found


def test_failure_report_names_the_literal_that_blocks_an_infeasible_problem(underwater):
    """Reach a without ever being at the surface: never localized, the belief cannot clear the cave ceiling's
    gap with 0.95 (docs/scenarios.md), so extensions through the gap are cut by !o; the report says so, with
    a best bound below the threshold near the ceiling, and that no belief got good measurements."""
    result = plan(underwater, "G !o & G !c & F a", seed=0, max_iterations=6)
    assert not result.success and result.stop == "max_iterations"
    report = result.report
    assert report.furthest_state == result.verification.dfa_states[-1] and report.distance == 1
    assert report.transition is not None and report.transition[0] == report.furthest_state
    blocked = report.blocked[0]
    assert blocked.atom == "!o" and 0.5 < blocked.best < 0.95 and blocked.cuts > 0
    assert 35 < blocked.where[1] < 75  # below or at the ceiling (y in [50, 70])
    (needed,) = report.needed
    assert needed.atom == "a" and needed.best < 0.95
    assert not report.localized and report.tightest_spread > 4.0
    assert needed.spread_there is not None and needed.spread_there[0] >= report.tightest_spread
    text = report.text
    assert "blocked by !o: P(outside o) reached at most" in text and "never reached a good-measurement" in text
    assert text.index("needed a: P(inside a)") < text.index("blocked by !o")  # a never reached: it leads


def test_a_shortfall_says_how_spread_the_closest_belief_was_and_its_risk():
    from simba_cli.planning.report import LiteralShortfall

    near = LiteralShortfall(
        "pylon",
        0.7822,
        0.99,
        (130.2, 60.0),
        inradius=2.0,
        spread_limit=0.86,
        tightest=0.434,
        spread_there=(0.31, 1.24),
        risk_there=0.00118,
    )
    assert near.text == (
        "pylon: P(inside pylon) reached at most 0.7822 < 0.99 near (130.2, 60.0), where the "
        "belief's position std was 0.31 in its narrowest direction and 1.24 in its widest (the "
        "narrowest meets the necessary 0.86; the region must also hold the spread along the other "
        "directions), after subtracting the risk 0.00118 charged by then"
    )
    enough = replace(near, risk_there=0.0, spread_enough=0.62)
    assert (
        "(the narrowest meets the necessary 0.86; 0.62 in every direction would suffice at its centre)" in enough.text
    )
    wide = LiteralShortfall(
        "pylon", 0.7822, 0.99, (130.2, 60.0), inradius=2.0, spread_limit=0.86, tightest=0.434, spread_there=(0.95, 1.24)
    )
    assert "1.24 in its widest (it needs at most 0.86 in some direction)" in wide.text


def mark_problem(tmp_path, half_width: float):
    """tests/data/minimal.yaml with the same R everywhere (position 0.2 m) and a square mark of the given
    half-width at (8, 8) to reach with 0.95: `G !o & F mark`."""
    from simba_cli.problem.loader import load_problem

    doc = yaml.safe_load((DATA / "minimal.yaml").read_text())
    doc["measurement_noise"] = {"default": {"diag": [0.04, 0.04, 0.01, 0.01]}}
    doc["system"]["state_bounds"] = [None, None, [-1, 1], [-1, 1]]
    w = half_width
    doc["regions"]["mark"] = {"box": [[8 - w, 8 + w], [8 - w, 8 + w]]}
    doc["propositions"] = {"mark": {"region": "mark"}, "o": {"region": "o", "probability": 0.9}}
    doc["formulas"] = {"calibrate": "G !o & F mark"}
    path = tmp_path / "mark.yaml"
    path.write_text(yaml.safe_dump(doc))
    return load_problem(path)


def test_a_region_too_small_for_any_belief_is_refused_before_planning(tmp_path):
    """A 2 cm mark needs a position std of at most 0.01 / Phi^-1(0.95) = 6 mm, and no belief of this filter
    gets below 0.11 m (geometry.tightest_spread): the formula is unsatisfiable in the problem, said at once."""
    from scipy.special import ndtri

    from simba_cli.geometry import spread_limit, tightest_spread

    problem = mark_problem(tmp_path, 0.01)
    r, limit = spread_limit(problem.regions["mark"], 0.95)
    assert r == pytest.approx(0.01, rel=1e-6) and limit == pytest.approx(0.01 / ndtri(0.95), rel=1e-6)
    assert tightest_spread(problem) > 0.1
    result = plan(problem, "G !o & F mark", seed=0, max_iterations=3)
    assert not result.success and result.stop == "no_task_plan" and result.stats.iterations == 0
    assert "mark needs a position std of at most 0.00608" in result.reason
    assert "no belief gets below 0.111" in result.reason


def test_failure_report_says_when_no_belief_reached_is_tight_enough_for_the_goal(tmp_path):
    """A 40 cm mark at 0.95 needs a std of at most 0.122, which the filter could reach (its floor is 0.111), but
    the search's beliefs stay at 0.148 or more in 3 iterations: the report names the mark first with both
    numbers, and says that the problem lists no noise regions instead of 'never reached' one."""
    result = plan(mark_problem(tmp_path, 0.2), "G !o & F mark", seed=0, max_iterations=3)
    assert not result.success
    report = result.report
    (needed,) = report.needed
    assert needed.atom == "mark" and needed.best < 0.95 and needed.too_spread
    assert needed.inradius == pytest.approx(0.2, rel=1e-6) and 0.11 < needed.spread_limit < needed.tightest
    assert needed.tightest <= report.tightest_spread + 1e-12
    text = report.text
    assert "needed mark" in text and "no belief the search reached can hold it" in text
    assert "blocked by" not in text or text.index("needed mark") < text.index("blocked by")
    assert "measurements are the same everywhere" in text and "never reached" not in text
    assert report.to_dict()["needed"][0]["spread_limit"] == needed.spread_limit


def test_failure_report_names_a_needed_outside_literal():
    """F (a & X !a) on the 2 m box a with 0.95: one step after a belief is surely inside a it cannot be surely
    outside (a step moves the mean at most 0.37 m), so the run stalls in the state after a, and the report
    names the outside literal that transition needs, with its best bound there."""
    from simba_cli.problem.loader import load_problem

    problem = load_problem(DATA / "minimal.yaml")
    result = plan(problem, "F (a & X !a)", seed=0, max_iterations=3)
    assert not result.success
    report = result.report
    assert report.transition is not None
    (needed,) = report.needed
    assert needed.atom == "!a" and 0.0 <= needed.best < 0.95
    assert "needed !a: P(outside a)" in report.text


def test_the_default_planner_plans_a_problem_without_speed_bounds():
    """tests/data/minimal.yaml bounds no velocity: the guide's step and the extension lengths come from the
    steering law's cruise, and sba-simba finds a plan that the independent check accepts."""
    from simba_cli.problem.loader import load_problem

    problem = load_problem(DATA / "minimal.yaml")
    assert np.isinf(problem.system.position_reach).all()
    result = plan(problem, problem.formula("reach"), seed=0, max_iterations=20)
    assert result.success and result.verification.accepting and result.stats.guide_tree_size > 1
    assert 5 <= result.options.max_steps < 34  # not L / (3 r) with the old r = L / 100


def test_an_unsatisfiable_formula_is_a_clear_outcome(corridor):
    for formula in ("false", "F goal & G !goal"):
        result = plan(corridor, formula, seed=0, max_iterations=3)
        assert not result.success and result.stop == "no_task_plan" and result.stats.iterations == 0
        assert "unsatisfiable" in result.reason and result.report is None
        assert result.unsatisfiable and not result.has_steps and not result.written(partial=True)
    assert not plan(corridor, corridor.formula("reach"), seed=0, max_iterations=1).unsatisfiable


def test_planner_defaults_are_derived_from_the_problem(corridor, underwater):
    from simba_cli.planning.space import resolve_options, safe_lookahead

    for problem in (corridor, underwater):
        options = resolve_options(problem, problem.planner.model_copy(update={"max_steps": None}))
        extent = float((problem.workspace[:, 1] - problem.workspace[:, 0]).max())
        reach = float(problem.system.position_reach.min())
        assert options.guide_radius == pytest.approx(extent / 20)
        cruise = options.steer_lookahead / 0.75  # the largest look-ahead that keeps the bounds
        assert 0 < cruise <= extent / 5 * (1 + 1e-12)
        assert options.steer_lookahead == pytest.approx(safe_lookahead(problem, extent / 5) * 0.75)
        assert options.max_steps == min(200, max(5, int(np.ceil(extent / (3 * reach)))))
    assert resolve_options(underwater, underwater.planner).max_steps == 45  # as the problem file says
    # the velocity bound |v| <= 2 limits the underwater look-ahead (cruise about 0.5 x look-ahead with its K)
    assert 3.5 < safe_lookahead(underwater, 36.0) < 4.5
