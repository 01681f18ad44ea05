"""The plan checker: the static check names the first tampered step, and the Monte Carlo execution of the
closed loop agrees with the belief model (empirical literal probabilities at or above their thresholds,
tracking-error covariance = Sigma + Lambda)."""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from simba_cli.belief import belief_model, bounds, holds, initial_belief, propagate, symbols
from simba_cli.planning.check import check_plan, clopper_pearson, inside_regions, monte_carlo
from simba_cli.spec.errors import SpecError
from simba_cli.spec.loader import load_problem

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
CORRIDOR_WAYPOINTS = [(5, 5), (8, 10), (12, 10), (17, 10)]


def steer_through(model, x0, waypoints, speed: float = 1.5, tol: float = 0.5, dt: float = 0.5) -> np.ndarray:
    """Nominal accelerations (steps, d) that fly a d-dimensional double integrator (state [p, v]) through
    `waypoints` at `speed`."""
    x = np.array(x0, dtype=float)
    d = len(x) // 2
    controls = []
    for target in np.asarray(waypoints, dtype=float):
        while (dist := np.linalg.norm(target - x[:d])) >= tol:
            wanted = (target - x[:d]) / dist * min(speed, dist)
            u = np.clip((wanted - x[d:]) / dt, -1.0, 1.0)
            controls.append(u)
            x = model.A @ x + model.B @ u
    return np.array(controls)


def handmade_plan(problem, controls: np.ndarray, formula: str) -> dict:
    """A plan file (issue 5's JSON fields) built from the belief layer and the DFA directly, without the
    planner: one control segment per step, beliefs from `propagate`, labels, DFA states after each label."""
    from simba_cli.logic import problem_dfa

    model = belief_model(problem)
    b0 = initial_belief(problem)
    path = propagate(model, b0, controls)
    means = np.concatenate([b0.mean[None], path.means])
    Sigma = np.concatenate([b0.Sigma[None], path.Sigma])
    Lambda = np.concatenate([b0.Lambda[None], path.Lambda])
    p_in, p_out = bounds(model, means, Sigma + Lambda)
    labels = symbols(model, *holds(model, p_in, p_out))
    dfa = problem_dfa(problem, formula)[0]
    states = dfa.run(labels)[1:]
    steps = [{"k": k, "nominal_state": means[k].tolist(),
              "nominal_control": controls[k].tolist() if k < len(controls) else None,
              "Sigma": Sigma[k].tolist(), "Lambda": Lambda[k].tolist(), "dfa_state": int(states[k]),
              "symbol": sorted(str(a) for a in labels[k]),
              "bounds": {name: {"inside": float(p_in[k, j]), "outside": float(p_out[k, j])}
                         for j, name in enumerate(model.propositions)}}
             for k in range(len(means))]
    return {"problem": problem.name, "problem_sha256": problem.sha256, "formula": formula, "planner": "handmade",
            "seed": 0, "options": {}, "success": states[-1] in dfa.accepting, "time_s": 0.0, "iterations": 0,
            "belief_tree_size": 0, "guide_tree_size": 0, "guide_found": False,
            "controls": [{"u_check": u.tolist(), "steps": 1} for u in controls], "steps": steps}


@pytest.fixture(scope="module")
def corridor():
    return load_problem(PROBLEMS / "corridor.yaml")


@pytest.fixture(scope="module")
def corridor_plan(corridor):
    model = belief_model(corridor)
    controls = steer_through(model, corridor.initial.mean, CORRIDOR_WAYPOINTS)
    return handmade_plan(corridor, controls, corridor.formula("reach"))


# ---------------------------------------------------------------------------------------------- static check

def test_untouched_plan_passes(corridor, corridor_plan):
    report = check_plan(corridor, corridor_plan)
    assert report.ok and report.accepting and not report.differences
    assert report.first_failure is None
    assert report.max_relative_error <= 1e-12
    assert report.to_dict()["ok"] is True


def test_changed_control_segment_is_named_at_the_next_belief(corridor, corridor_plan):
    plan = copy.deepcopy(corridor_plan)
    plan["controls"][10]["u_check"][0] += 0.05
    report = check_plan(corridor, plan)
    assert not report.ok
    first = report.first_difference
    # the control applied from step 10 is stored with step 10; the belief it produces is step 11
    assert (first.k, first.field) == (10, "nominal_control")
    fields = {d.field: d.k for d in report.differences}
    assert fields["nominal_state"] == 11


def test_changed_stored_belief_is_named(corridor, corridor_plan):
    plan = copy.deepcopy(corridor_plan)
    plan["steps"][7]["Sigma"][0][0] *= 1 + 1e-6
    report = check_plan(corridor, plan)
    assert not report.ok and report.accepting
    assert (report.first_difference.k, report.first_difference.field) == (7, "Sigma")


def test_rounding_below_tolerance_passes(corridor, corridor_plan):
    plan = copy.deepcopy(corridor_plan)
    plan["steps"][7]["Sigma"][0][0] *= 1 + 1e-12
    assert check_plan(corridor, plan).ok


def test_tampered_label_is_named(corridor, corridor_plan):
    plan = copy.deepcopy(corridor_plan)
    k = next(k for k, s in enumerate(plan["steps"]) if "goal" in s["symbol"])
    plan["steps"][k - 1]["symbol"] = sorted(set(plan["steps"][k - 1]["symbol"]) - {"!goal"} | {"goal"})
    report = check_plan(corridor, plan)
    assert not report.ok
    assert (report.first_difference.k, report.first_difference.field) == (k - 1, "symbol")
    assert "goal" in report.first_difference.stored and "goal" not in report.first_difference.recomputed


def test_plan_truncated_before_acceptance_fails_at_its_last_step(corridor, corridor_plan):
    plan = copy.deepcopy(corridor_plan)
    first_goal = next(k for k, s in enumerate(plan["steps"]) if "goal" in s["symbol"])
    plan["steps"] = plan["steps"][:first_goal]
    plan["steps"][-1]["nominal_control"] = None
    plan["controls"] = plan["controls"][:first_goal - 1]
    report = check_plan(corridor, plan)
    assert not report.ok and not report.accepting and not report.differences
    assert report.failed_step == first_goal - 1 == report.first_failure
    assert "not accepting" in report.reason


def test_plan_for_another_problem_is_refused(corridor, corridor_plan):
    other = load_problem(PROBLEMS / "underwater.yaml")
    with pytest.raises(SpecError, match="problem_sha256"):
        check_plan(other, corridor_plan)
    plan = dict(corridor_plan, problem_sha256="0" * 64)
    with pytest.raises(SpecError):
        check_plan(corridor, plan)


def test_malformed_step_is_bad_input(corridor, corridor_plan):
    plan = copy.deepcopy(corridor_plan)
    plan["steps"][3]["Lambda"] = [[1.0, 0.0]]
    with pytest.raises(SpecError, match=r"steps\[3\]\.Lambda"):
        check_plan(corridor, plan)


# ---------------------------------------------------------------------------------------------- Monte Carlo

def test_clopper_pearson_against_binomial_tails():
    from scipy.stats import binom

    low, high = clopper_pearson(np.array([0, 3, 97, 100]), 100, 0.95)
    assert low[0] == 0.0 and high[-1] == 1.0
    # the exact interval's ends are where the binomial tail probabilities equal (1 - confidence) / 2
    assert binom.sf(2, 100, low[1]) == pytest.approx(0.025, rel=1e-6)
    assert binom.cdf(97, 100, high[2]) == pytest.approx(0.025, rel=1e-6)


def test_inside_regions_matches_region_contains(corridor):
    model = belief_model(corridor)
    points = np.random.default_rng(3).uniform(0, 20, size=(5000, 2))
    inside = inside_regions(model, points)
    for j, name in enumerate(model.propositions):
        region = corridor.regions[corridor.propositions[name].region]
        np.testing.assert_array_equal(inside[:, j], region.contains(points))


def test_monte_carlo_claimed_literals_hold_and_traces_satisfy(corridor, corridor_plan, monkeypatch):
    import simba_cli.planning.check as check

    monkeypatch.setattr(check, "CHUNK", 1500)   # 4,000 runs in three chunks
    runs = 4000
    report = monte_carlo(corridor, corridor_plan, runs, np.random.default_rng(5), keep_paths=runs)
    assert report.ok and not report.violations
    claimed = sum(len(s["symbol"]) for s in corridor_plan["steps"])
    assert len(report.literals) == claimed
    for c in report.literals:
        assert c.high >= c.threshold
    # the runs' own traces, evaluated from the kept true paths directly: never in the wall, once in the goal
    paths = report.paths
    wall, goal = corridor.regions["wall"], corridor.regions["goal"]
    flat = paths.reshape(-1, 2)
    in_wall = wall.contains(flat).reshape(paths.shape[:2])
    in_goal = goal.contains(flat).reshape(paths.shape[:2])
    assert report.satisfied == int(np.count_nonzero(~in_wall.any(axis=1) & in_goal.any(axis=1)))
    assert report.satisfaction > 0.9
    # empirical P(inside) per step is the fraction of kept paths inside
    j = report.propositions.index("goal")
    np.testing.assert_allclose(report.p_inside[:, j], in_goal.mean(axis=0))


def assert_covariance_close(empirical: np.ndarray, expected: np.ndarray, rel: float):
    scale = np.sqrt(np.outer(np.diag(expected), np.diag(expected)))
    assert np.all(np.abs(empirical - expected) <= rel * scale), (empirical, expected)


@pytest.mark.parametrize("filter_noise", ["true", "estimate", "nominal"])
def test_tracking_error_covariance_is_sigma_plus_lambda_with_one_noise_level(corridor, filter_noise):
    """With the same R everywhere, every filter-noise choice is the planner's model, so cov(x - x_check)
    must equal Sigma + Lambda up to sampling error (about 2 % at 8,000 runs)."""
    uniform = dataclasses.replace(corridor, noise=dataclasses.replace(corridor.noise, entries=()))
    model = belief_model(uniform)
    controls = steer_through(model, uniform.initial.mean, CORRIDOR_WAYPOINTS)
    plan = handmade_plan(uniform, controls, "G !wall")
    report = monte_carlo(uniform, plan, 8000, np.random.default_rng(7), filter_noise=filter_noise)
    for k in (1, 5, len(controls) // 2, len(controls)):
        assert_covariance_close(report.error_covariance[k], report.planned_covariance[k], rel=0.08)
        assert np.all(np.abs(report.error_mean[k]) <= 0.1 * np.sqrt(np.diag(report.planned_covariance[k])))


def test_tracking_error_covariance_on_the_corridor(corridor, corridor_plan):
    """With the beacon, the filter that uses the R of the measurement it received (the default) tracks
    Sigma + Lambda; the one that assumes R at the nominal state trusts beacon-grade fixes from runs that
    have already left the beacon, and its error grows well beyond the plan's (docs/checking.md)."""
    true = monte_carlo(corridor, corridor_plan, 8000, np.random.default_rng(8), filter_noise="true")
    nominal = monte_carlo(corridor, corridor_plan, 8000, np.random.default_rng(8), filter_noise="nominal")
    steps = len(corridor_plan["steps"])
    for k in (1, 4, 8, 12, steps // 2, steps - 1):
        assert_covariance_close(true.error_covariance[k], true.planned_covariance[k], rel=0.1)
    position = list(corridor.system.position)
    empirical, planned = nominal.position_std(position)
    assert np.all(empirical[12:] > 1.2 * planned[12:])


def test_monte_carlo_flags_a_false_claim_loudly(corridor, corridor_plan):
    """A plan that claims `goal` one step early (before the belief is in the goal) is contradicted."""
    plan = copy.deepcopy(corridor_plan)
    k = next(k for k, s in enumerate(plan["steps"]) if "goal" in s["symbol"])
    plan["steps"][k - 2]["symbol"] = sorted(set(plan["steps"][k - 2]["symbol"]) - {"!goal"} | {"goal"})
    # and one that claims `beacon` (not read by the formula) far from the beacon: a shortfall, not a violation
    far = len(plan["steps"]) - 1
    plan["steps"][far]["symbol"] = sorted(set(plan["steps"][far]["symbol"]) - {"!beacon"} | {"beacon"})
    report = monte_carlo(corridor, plan, 2000, np.random.default_rng(9))
    assert not report.ok
    assert [(c.k, c.atom) for c in report.violations] == [(k - 2, "goal")]
    assert [(c.k, c.atom) for c in report.other_shortfalls] == [(far, "beacon")]
    assert report.to_dict()["violations"][0]["below_threshold"] is True


def test_monte_carlo_is_reproducible_and_refuses_bad_input(corridor, corridor_plan):
    a = monte_carlo(corridor, corridor_plan, 500, np.random.default_rng(1))
    b = monte_carlo(corridor, corridor_plan, 500, np.random.default_rng(1))
    assert a.to_dict() | {"time_s": 0} == b.to_dict() | {"time_s": 0}
    with pytest.raises(SpecError):
        monte_carlo(corridor, corridor_plan, 10, np.random.default_rng(1), filter_noise="psychic")
    with pytest.raises(SpecError):
        monte_carlo(load_problem(PROBLEMS / "underwater.yaml"), corridor_plan, 10, np.random.default_rng(1))


def test_planner_plan_round_trips_through_the_plan_file_and_holds(tmp_path, corridor):
    from simba_cli.io.plan import read_plan, write_plan
    from simba_cli.planning import plan

    result = plan(corridor, corridor.formula("reach"), seed=1, max_iterations=50)
    assert result.success
    path = write_plan(result, corridor, tmp_path / "plan.json")
    document = read_plan(path)
    report = check_plan(corridor, document, file=str(path))
    assert report.ok, report.summary
    runs = monte_carlo(corridor, document, 2000, np.random.default_rng(2))
    assert runs.ok and runs.satisfaction > 0.9


def test_nominal_filter_noise_follows_the_planners_noise_rule():
    """"nominal" filters with the R the planner assumed: R at the nominal state by default, and with
    `measurement_noise.confidence` the beacon's R only where the belief is surely in the beacon."""
    import yaml

    from simba_cli.belief import belief_model, noise_at
    from simba_cli.planning import plan
    from simba_cli.planning.check import planned_noise
    from simba_cli.spec import ProblemFile, build_problem

    doc = yaml.safe_load((PROBLEMS / "corridor.yaml").read_text())
    for confidence in (None, 0.9):
        doc["measurement_noise"]["confidence"] = confidence
        problem = build_problem(ProblemFile.model_validate(doc), "corridor.yaml", "x")
        result = plan(problem, problem.formula(), seed=4, max_iterations=20)
        model = belief_model(problem)
        assumed = planned_noise(model, result.verification)[:, 0, 0]
        at_nominal = noise_at(model, result.verification.means[1:, :2])[:, 0, 0]
        if confidence is None:
            np.testing.assert_array_equal(assumed, at_nominal)
        else:
            good = assumed < 1
            assert good.any() and np.all(at_nominal[good] < 1)
