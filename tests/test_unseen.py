"""Problems written from docs/problem-format.md alone after the planner's defaults were settled, by people who
had not read the planner or the shipped problems: an orchard robot with position fixes in one lane and at a
base; a 3D single integrator in a mine shaft; a damped boat in continuous time with a correlated R and Until
formulas; a 2 m tabletop single integrator with 0.99 thresholds; a 5 km sea survey with a jammed GPS zone; a
3D diver-propulsion vehicle with fixes only near the surface and hull and half-space obstacles; a ground
robot with a D matrix and a given Lambda0; a motion-capture lab with one R everywhere and a four-visit patrol.
A second round added: a velocity-controlled workshop robot with rotated polygons and correlated covariances;
a 50 mm micro-positioning stage in continuous time with a microscope; a 40 km survey UAV past a GPS jammer
(worse measurements); a hospital robot with Until, next, release and weak until over six propositions; a
0.3 m gap at dt = 0.04 s; a 3D triple integrator with a position-only sensor and overlapping noise regions; a
harbour patrol in any order and a -> b -> a; a rail cart; and a shuttle along a wall whose GPS region is drawn
past the workspace's edge.
Planned with the defaults, every plan must hold when executed (no VIOLATION in the realistic Monte Carlo);
a calibration mark smaller than any belief can be is refused before planning."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import ROOT

from simba_cli.check import monte_carlo
from simba_cli.planning import plan
from simba_cli.problem import load_problem

UNSEEN = ROOT / "tests" / "data" / "unseen"


@pytest.mark.parametrize(
    "name, formula",
    [
        ("orchard", "deliver"),
        ("orchard", "inspect"),
        ("shaft", "reach"),
        ("shaft", "via"),
        ("harbour_boat", "dock_then_any"),
        ("harbour_boat", "charge_first"),
        ("tabletop", "seq"),
        ("tabletop", "strict"),
        ("sea_survey", "unordered"),
        ("sea_survey", "two_surveys"),
        ("dpv", "survey"),
        ("dpv", "sequence"),
        ("warehouse_robot", "charge_then_exit"),
        ("warehouse_robot", "inspect_recharge"),
        ("mocap_lab", "patrol"),
        ("mocap_lab", "patrol_guarded"),
        ("uwb_workshop", "tour"),
        ("uwb_workshop", "tour_rev"),
        ("microstage", "assemble"),
        ("uav_survey", "mission"),
        ("uav_survey", "through_jam"),
        ("hospital", "deliver"),
        ("hospital", "implies"),
        ("aisle_tight", "to_dock"),
        ("drone_triple", "pick"),
        ("drone_triple", "round_trip"),
        ("harbour_patrol", "any_order"),
        ("harbour_patrol", "a_b_a"),
        ("rail_cart", "inspect"),
        ("wall_run", "shuttle"),
    ],
)
def test_plans_on_unseen_problems_hold_in_execution(name, formula):
    problem = load_problem(UNSEEN / f"{name}.yaml")
    result = plan(problem, problem.formula(formula), seed=0, max_iterations=40)
    assert result.success, result.reason
    report = monte_carlo(problem, result, 2000, np.random.default_rng(0))
    assert not report.violations
    assert report.satisfaction > 0.8


def test_a_mark_smaller_than_any_belief_is_refused_before_planning():
    from simba_cli.logic import unsatisfiable

    problem = load_problem(UNSEEN / "mocap_infeasible.yaml")
    why = unsatisfiable(problem, problem.formula("calibrate"))
    assert why is not None and "mark needs a position std of at most 0.0043" in why
    result = plan(problem, problem.formula("calibrate"), seed=0, max_iterations=3)
    assert not result.success and result.stop == "no_task_plan" and result.stats.iterations == 0


def test_the_drone_hall_is_feasible_through_the_fix_layer():
    """An outside tester's hall: UWB fixes only above z = 7, a duct at 7.5-8.5 across it, the pick-up low in an
    aisle. Climbing above the duct, crossing at z = 9 and descending into the aisle holds, also when executed.
    The planner does not find such a plan yet (docs/checking.md); this keeps the witness honest."""
    from simba_cli.planning.waypoints import steer_plan

    problem = load_problem(UNSEEN / "drone_hall.yaml")
    result = steer_plan(problem, problem.formula("pick"), [[2, 2, 9], [29.5, 8, 9], [29.5, 8, 1.75]], hold=5)
    assert result.success, result.reason
    report = monte_carlo(problem, result, 1000, np.random.default_rng(0))
    assert not report.violations and report.satisfaction > 0.9


def test_a_plan_an_overshooting_loop_breaks_in_execution_is_refused():
    """The corridor between an obstacle and a beacon, with a lateral loop that swings 0.88 of an offset back past
    the nominal: the gated model's plan holds for a robot that degrades unplanned fixes (the theorem's model),
    but with the realistic filter the runs that strayed into the beacon are pushed into the obstacle. The
    execution judge runs the found plan and refuses it, naming the literal and the overshoot."""
    problem = load_problem(UNSEEN / "overshoot_corridor.yaml")
    assert problem.system.fix_overshoot == pytest.approx(0.88, abs=0.01) and problem.needs_execution_check
    assert any("overshoots" in note for note in problem.notes)
    result = plan(problem, problem.formula("reach"), seed=0, max_iterations=3)
    assert not result.success and result.stop == "execution_failed" and result.partial
    assert result.verification.accepting and "overshoots (0.88" in result.reason and "!o at step" in result.reason
    assert result.reason.startswith("no plan within 3 iterations, after the execution judge refused ")
    low = [c for c in result.execution.literals if c.in_formula and c.below_bound]
    assert low and all(c.atom == "!o" for c in low)
    degraded = monte_carlo(problem, (result.formula, result.nominal_controls), 2000, np.random.default_rng(1), "plan")
    assert not [c for c in degraded.literals if c.in_formula and c.below_bound]
    from simba_cli.check import check_plan
    from simba_cli.io.plan import plan_document, stored_plan

    document = plan_document(result, problem)
    assert document["execution"]["refused"] and not document["success"]
    report = check_plan(problem, stored_plan(problem, document))
    assert report.ok and report.execution_refused and "execution judge refused it" in report.summary


def test_only_overshooting_loops_are_judged_in_execution():
    """The shipped and unseen problems' loops carry at most a few percent of an offset past the nominal, far from
    mattering (the chance Phi(-z / w) is below every gate), so their plans are returned as the model accepts
    them."""
    files = [*(ROOT / "problems").glob("*.yaml"), *(ROOT / "problems" / "suite").glob("*.yaml"), *UNSEEN.glob("*.yaml")]
    judged = {path.stem for path in files if load_problem(path).needs_execution_check}
    assert judged == {"overshoot_corridor"}
    assert max(load_problem(path).system.fix_overshoot for path in files if path.stem not in judged) < 0.05


def test_noise_many_orders_apart_keeps_the_innovation_covariance():
    """R = 1e-12 in a beacon and 1e+12 elsewhere: adding the difference to an innovation covariance that holds
    1e+12 would cancel it, so those rows are computed with their own R; the plan holds and its covariances
    match the fold where both are exact."""
    from dataclasses import replace

    from simba_cli.belief import belief_model, initial_belief, propagate

    problem = load_problem(UNSEEN / "extreme_noise.yaml")
    assert not belief_model(problem).noise.fold_exact
    result = plan(problem, problem.formula("reach"), seed=0, max_iterations=10)
    assert result.success, result.reason
    assert np.all(np.linalg.eigvalsh(result.Sigma) > -1e-12)
    underwater = load_problem(ROOT / "problems" / "underwater.yaml")
    model = belief_model(underwater)
    controls = np.tile([0.5, 0.8], (40, 1))
    folded = propagate(model, initial_belief(underwater), controls)
    unfolded = replace(model, noise=replace(model.noise, fold_exact=False))
    redone = propagate(unfolded, initial_belief(underwater), controls)
    assert np.allclose(folded.Sigma, redone.Sigma, rtol=1e-9, atol=1e-12)


def test_a_failure_near_a_worse_region_says_the_model_assumed_its_r():
    """The jammer strip: a short run fails, and its report says that no region measures better and that near
    the jammer the model assumed the worst R; the steered plan that keeps its distance holds in execution."""
    from simba_cli.planning.waypoints import steer_plan

    problem = load_problem(UNSEEN / "jammer_edge.yaml")
    result = plan(problem, problem.formula(), seed=2, max_iterations=2)
    assert not result.success
    text = result.report.text
    assert "no listed noise region measures better than the default" in text, text
    assert "near jammer (an R not below the default's) the model assumed the worst R of the map" in text, text
    witness = steer_plan(problem, problem.formula(), [[1.5, 9.1], [28.3, 9.1], [28.95, 9.05]], hold=10, tolerance=0.2)
    assert witness.success, witness.reason
    assert not monte_carlo(problem, witness, 1000, np.random.default_rng(0)).violations


def test_a_slow_robot_s_derived_look_ahead_keeps_its_speed_limit():
    """The rover's safe look-ahead is below 1 % of its 800 m extent: the derivation bisects on instead of
    returning 1 % (which cruised at 0.37 m/s against a 0.15 m/s bound), and its straight runs keep the bounds."""
    from simba_cli.planning.space import _straight_runs, resolve_options

    problem = load_problem(UNSEEN / "rover_slow.yaml")
    lookahead = resolve_options(problem, problem.planner).steer_lookahead
    assert 0.0 < lookahead < 0.01 * 800
    directions = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.7071, 0.7071]])
    assert np.all(_straight_runs(problem, directions, lookahead, 120)[2] == 120)
    assert np.any(_straight_runs(problem, directions, 0.01 * 800, 120)[2] < 120)


def test_a_refused_plan_written_partial_checks_as_refused(tmp_path, capsys):
    """`simba plan --write-partial` writes the plan the execution judge refused (exit 1), and `simba check`
    says it holds in the model and that the judge refused it (exit 0), not that its header contradicts it."""
    from simba_cli.cli import main

    path, out = UNSEEN / "overshoot_corridor.yaml", tmp_path / "refused.json"
    assert main(["plan", str(path), "--max-iterations", "3", "--write-partial", "-o", str(out), "-q"]) == 1
    assert "execution judge refused" in " ".join(capsys.readouterr().err.split())
    assert main(["check", str(path), str(out)]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "plan holds" in text and "simba plan's execution judge refused it" in text, text
