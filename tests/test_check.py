"""The plan checker: the static check names the first tampered step, and the Monte Carlo execution of the
closed loop agrees with the belief model (empirical literal probabilities at or above their thresholds,
tracking-error covariance = Sigma + Lambda)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from helpers import CORRIDOR_WAYPOINTS, handmade_plan, steer_through

from simba_cli.belief import belief_model
from simba_cli.check import check_plan, clopper_pearson, monte_carlo
from simba_cli.check.montecarlo import point_inside
from simba_cli.errors import FormulaError, SpecError
from simba_cli.io.plan import load_plan, stored_plan
from simba_cli.problem.compiled import Atom


def checked(problem, plan: dict):
    """`check_plan` of a plan file's dict, validated against `problem` as `load_plan` does."""
    return check_plan(problem, stored_plan(problem, plan))


# ---------------------------------------------------------------------------------------------- static check


def test_untouched_plan_passes(corridor, corridor_plan):
    report = checked(corridor, corridor_plan)
    assert report.ok and report.accepting and not report.differences
    assert report.first_failure is None
    assert report.max_relative_error <= 1e-12
    assert report.to_dict()["ok"] is True


def test_stored_plan_holds_the_file_s_arrays(corridor, corridor_plan):
    stored = stored_plan(corridor, corridor_plan)
    steps = corridor_plan["steps"]
    assert len(stored.means) == len(steps) and stored.formula == corridor.formula("reach")
    assert stored.nominal_controls.shape == (len(steps) - 1, corridor.system.m)
    np.testing.assert_array_equal(stored.nominal_controls, [seg["u_check"] for seg in corridor_plan["controls"]])
    np.testing.assert_array_equal(stored.step_controls, stored.nominal_controls)
    np.testing.assert_array_equal(stored.Sigma[7], steps[7]["Sigma"])
    assert stored.propositions == tuple(corridor.propositions)
    assert [sorted(map(str, s)) for s in stored.symbols] == [st["symbol"] for st in steps]
    assert list(stored.dfa_states) == [st["dfa_state"] for st in steps]


def test_changed_control_segment_is_named_at_the_next_belief(corridor, corridor_plan):
    plan = corridor_plan
    plan["controls"][10]["u_check"][0] += 0.05
    report = checked(corridor, plan)
    assert not report.ok
    first = report.first_difference
    # the control applied from step 10 is stored with step 10; the belief it produces is step 11
    assert (first.k, first.field) == (10, "nominal_control")
    fields = {d.field: d.k for d in report.differences}
    assert fields["nominal_state"] == 11


def test_changed_stored_belief_is_named(corridor, corridor_plan):
    plan = corridor_plan
    plan["steps"][7]["Sigma"][0][0] *= 1 + 1e-6
    report = checked(corridor, plan)
    assert not report.ok and report.accepting
    assert (report.first_difference.k, report.first_difference.field) == (7, "Sigma")


def test_rounding_below_tolerance_passes(corridor, corridor_plan):
    plan = corridor_plan
    plan["steps"][7]["Sigma"][0][0] *= 1 + 1e-12
    assert checked(corridor, plan).ok


def test_tampered_label_is_named(corridor, corridor_plan):
    plan = corridor_plan
    k = next(k for k, s in enumerate(plan["steps"]) if "goal" in s["symbol"])
    plan["steps"][k - 1]["symbol"] = sorted(set(plan["steps"][k - 1]["symbol"]) - {"!goal"} | {"goal"})
    report = checked(corridor, plan)
    assert not report.ok
    assert (report.first_difference.k, report.first_difference.field) == (k - 1, "symbol")
    assert "goal" in report.first_difference.stored and "goal" not in report.first_difference.recomputed


def test_plan_truncated_before_acceptance_fails_at_its_last_step(corridor, corridor_plan):
    plan = corridor_plan
    first_goal = next(k for k, s in enumerate(plan["steps"]) if "goal" in s["symbol"])
    plan["steps"] = plan["steps"][:first_goal]
    plan["steps"][-1]["nominal_control"] = None
    plan["controls"] = plan["controls"][: first_goal - 1]
    plan["success"] = False  # as a partial plan file says
    report = checked(corridor, plan)
    assert not report.ok and not report.accepting and not report.differences
    assert report.failed_step == first_goal - 1 == report.first_failure
    assert "not accepting" in report.reason


def test_plan_for_another_problem_is_refused(corridor, underwater, corridor_plan):
    with pytest.raises(SpecError, match="problem_sha256"):
        stored_plan(underwater, corridor_plan)
    plan = dict(corridor_plan, problem_sha256="0" * 64)
    with pytest.raises(SpecError):
        stored_plan(corridor, plan)


def test_malformed_step_is_bad_input(corridor, corridor_plan):
    plan = corridor_plan
    plan["steps"][3]["Lambda"] = [[1.0, 0.0]]
    with pytest.raises(SpecError, match=r"steps\[3\]\.Lambda"):
        stored_plan(corridor, plan)


def test_a_control_segment_of_no_steps_is_bad_input(corridor, corridor_plan):
    plan = corridor_plan
    plan["controls"][4]["steps"] = 0
    with pytest.raises(SpecError, match="at least one") as info:
        stored_plan(corridor, plan, file="plan.json")
    assert info.value.field == "controls" and info.value.file == "plan.json"


def test_load_plan_names_the_file(tmp_path, corridor, corridor_plan):
    import json

    path = tmp_path / "plan.json"
    plan = corridor_plan
    plan["steps"][3]["Lambda"] = [[1.0, 0.0]]
    path.write_text(json.dumps(plan))
    with pytest.raises(SpecError) as info:
        load_plan(path, corridor)
    assert info.value.file == str(path) and info.value.field == "steps[3].Lambda"


# ---------------------------------------------------------------------------------------------- Monte Carlo


def test_clopper_pearson_against_binomial_tails():
    from scipy.stats import binom

    low, high = clopper_pearson(np.array([0, 3, 97, 100]), 100, 0.95)
    assert low[0] == 0.0 and high[-1] == 1.0
    # the exact interval's ends are where the binomial tail probabilities equal (1 - confidence) / 2
    assert binom.sf(2, 100, low[1]) == pytest.approx(0.025, rel=1e-6)
    assert binom.cdf(97, 100, high[2]) == pytest.approx(0.025, rel=1e-6)


def test_point_inside_matches_region_contains(corridor):
    model = belief_model(corridor)
    points = np.random.default_rng(3).uniform(0, 20, size=(5000, 2))
    inside = point_inside(corridor, points, model.propositions)
    assert inside.shape == (5000, len(model.propositions))
    for j, name in enumerate(model.propositions):
        region = corridor.regions[corridor.propositions[name].region]
        np.testing.assert_array_equal(inside[:, j], region.contains(points))
    # any batch shape, any order and subset of the propositions, closed pieces (the wall's faces count)
    grid = points[:12].reshape(3, 4, 2)
    np.testing.assert_array_equal(
        point_inside(corridor, grid, ("wall", "goal")),
        inside[:12][:, [model.propositions.index("wall"), model.propositions.index("goal")]].reshape(3, 4, 2),
    )
    on_faces = np.array([[9.0, 4.0], [11.0, 15.0], [10.0, 8.0], [10.0, 10.0]])
    assert point_inside(corridor, on_faces, ("wall",))[:, 0].tolist() == [True, True, True, False]
    assert point_inside(corridor, points, ()).shape == (5000, 0)


def test_monte_carlo_claimed_literals_hold_and_traces_satisfy(corridor, corridor_plan, monkeypatch):
    import simba_cli.check.montecarlo as montecarlo

    monkeypatch.setattr(montecarlo, "CHUNK", 1500)  # 4,000 runs in three chunks
    runs = 4000
    report = monte_carlo(
        corridor, stored_plan(corridor, corridor_plan), runs, np.random.default_rng(5), keep_paths=runs
    )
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
    plan = stored_plan(uniform, handmade_plan(uniform, controls, "G !wall"))
    report = monte_carlo(uniform, plan, 8000, np.random.default_rng(7), filter_noise=filter_noise)
    for k in (1, 5, len(controls) // 2, len(controls)):
        assert_covariance_close(report.error_covariance[k], report.planned_covariance[k], rel=0.08)
        assert np.all(np.abs(report.error_mean[k]) <= 0.1 * np.sqrt(np.diag(report.planned_covariance[k])))


def test_tracking_error_covariance_on_the_corridor(corridor):
    """With the beacon, the filter that uses the R of the measurement it received (the default) tracks
    Sigma + Lambda. Under the paper's noise rule, a filter that assumes the plan's R (R at the nominal state)
    trusts beacon-grade fixes from runs that have already left the beacon, and its error grows well beyond
    the plan's (docs/checking.md); under the gated rule the plan counts on the beacon only where the belief
    is surely in it, and that filter tracks the plan too."""
    position = list(corridor.system.position)
    controls = steer_through(belief_model(corridor), corridor.initial.mean, CORRIDOR_WAYPOINTS)
    for rule in ("paper", "gated"):
        problem = corridor.with_noise_rule(rule)
        plan = stored_plan(problem, handmade_plan(problem, controls, problem.formula("reach")))
        true = monte_carlo(problem, plan, 8000, np.random.default_rng(8), filter_noise="true")
        nominal = monte_carlo(problem, plan, 8000, np.random.default_rng(8), filter_noise="nominal")
        steps = len(plan.means)
        for k in (1, 4, 8, 12, steps // 2, steps - 1):
            assert_covariance_close(true.error_covariance[k], true.planned_covariance[k], rel=0.1)
        empirical, planned = nominal.position_std(position)
        if rule == "paper":
            assert np.all(empirical[12:] > 1.2 * planned[12:])
        else:
            assert np.all(empirical[1:] < 1.1 * planned[1:])


def test_monte_carlo_flags_a_false_claim_loudly(corridor, corridor_plan, monkeypatch):
    """A plan whose claims hold `goal` two steps early (before the belief is in the goal) is contradicted.

    The claims `monte_carlo` tests are the labels of the plan's re-check (`verify_plan`), so the false
    claims are planted there: the re-check's label two steps before the goal gains `goal`, and the last
    label gains `beacon` (not read by the formula) far from the beacon: a shortfall, not a violation."""
    import simba_cli.check.montecarlo as montecarlo

    plan = stored_plan(corridor, corridor_plan)
    k = next(k for k, s in enumerate(corridor_plan["steps"]) if "goal" in s["symbol"])
    far = len(corridor_plan["steps"]) - 1
    honest = montecarlo.verify_plan

    def verify_with_false_claims(*args, **kwargs):
        result = honest(*args, **kwargs)
        for step, name in ((k - 2, "goal"), (far, "beacon")):
            result.symbols[step] = result.symbols[step] - {Atom(name, False)} | {Atom(name)}
        return result

    monkeypatch.setattr(montecarlo, "verify_plan", verify_with_false_claims)
    report = monte_carlo(corridor, plan, 2000, np.random.default_rng(9))
    assert not report.ok
    assert [(c.k, c.atom) for c in report.violations] == [(k - 2, "goal")]
    assert [(c.k, c.atom) for c in report.other_shortfalls] == [(far, "beacon")]
    assert report.to_dict()["violations"][0]["below_threshold"] is True


def test_monte_carlo_is_reproducible_and_refuses_bad_input(corridor, underwater, corridor_plan):
    plan = stored_plan(corridor, corridor_plan)
    a = monte_carlo(corridor, plan, 500, np.random.default_rng(1))
    b = monte_carlo(corridor, plan, 500, np.random.default_rng(1))
    assert a.to_dict() | {"time_s": 0} == b.to_dict() | {"time_s": 0}
    # a (formula, per-step controls) pair executes the same plan
    pair = monte_carlo(corridor, (plan.formula, plan.nominal_controls), 500, np.random.default_rng(1))
    assert pair.to_dict() | {"time_s": 0} == a.to_dict() | {"time_s": 0}
    with pytest.raises(SpecError):
        monte_carlo(corridor, plan, 10, np.random.default_rng(1), filter_noise="psychic")
    with pytest.raises(SpecError):
        monte_carlo(corridor, plan, 0, np.random.default_rng(1))
    # another problem's plan: refused when it is read, and its formula names propositions this one lacks
    with pytest.raises(SpecError, match="problem_sha256"):
        stored_plan(underwater, corridor_plan)
    with pytest.raises(FormulaError, match="wall"):
        monte_carlo(underwater, (plan.formula, plan.nominal_controls), 10, np.random.default_rng(1))


def test_planner_plan_round_trips_through_the_plan_file_and_holds(tmp_path, corridor):
    from simba_cli.io.plan import write_plan
    from simba_cli.planning import plan

    result = plan(corridor, corridor.formula("reach"), seed=1, max_iterations=50)
    assert result.success
    path = write_plan(result, corridor, tmp_path / "plan.json")
    stored = load_plan(path, corridor)
    np.testing.assert_array_equal(stored.nominal_controls, result.nominal_controls)
    report = check_plan(corridor, stored)
    assert report.ok, report.summary
    runs = monte_carlo(corridor, stored, 2000, np.random.default_rng(2))
    assert runs.ok and runs.satisfaction > 0.9
    # the PlanResult itself executes the same controls: the same report from the same generator
    direct = monte_carlo(corridor, result, 2000, np.random.default_rng(2))
    assert direct.to_dict() | {"time_s": 0} == runs.to_dict() | {"time_s": 0}


def test_nominal_filter_noise_follows_the_planners_noise_rule(corridor):
    """ "nominal" filters with the R the planner assumed: R at the nominal state under the paper's rule, and
    under the gated rule the beacon's R only where the belief is surely in the beacon."""
    from simba_cli.belief import noise_at
    from simba_cli.check.montecarlo import planned_noise
    from simba_cli.planning import plan

    for rule in ("paper", "gated"):
        problem = corridor.with_noise_rule(rule)
        result = plan(problem, problem.formula(), seed=4, max_iterations=20)
        model = belief_model(problem)
        assumed = model.noise.R[planned_noise(model, result.verification)][:, 0, 0]
        at_nominal = noise_at(model, result.verification.means[1:, :2])[:, 0, 0]
        if rule == "paper":
            np.testing.assert_array_equal(assumed, at_nominal)
        else:
            good = assumed < 1
            assert good.any() and np.all(at_nominal[good] < 1) and (at_nominal < 1).sum() > good.sum()


def test_a_run_two_literals_short_names_the_next_one_with_its_best_bound(corridor):
    """Steered only to the goal, a plan for `F (goal & F beacon)` ends one visit short: no single literal at
    its last step accepts, so the message names the literal that would have moved the run on (beacon) with its
    best bound since the run reached its final DFA state, and the step of that bound."""
    from simba_cli.check import verify_plan

    controls = steer_through(belief_model(corridor), corridor.initial.mean, CORRIDOR_WAYPOINTS)
    result = verify_plan(corridor, "G !wall & F (goal & F beacon)", controls)
    assert not result.accepting
    q = result.dfa_states[-1]
    stay = len(result.dfa_states) - next(i for i, s in enumerate(reversed(result.dfa_states)) if s != q)
    best = int(np.argmax(result.p_in[stay:, list(result.propositions).index("beacon")])) + stay
    bound = math.floor(result.p_in[best, list(result.propositions).index("beacon")] * 1e4) / 1e4
    assert (
        f"it needed beacon (P(inside beacon) >= 0.95, bound {bound:.4f} at step {best}, its best from step {stay} on"
    ) in result.reason, result.reason


def test_a_header_that_contradicts_the_re_check_is_named(corridor, corridor_plan):
    """A plan file that says success false although it holds, or records another gate than its problem's, is
    named as a difference; an unknown format version is bad input."""
    plan = dict(corridor_plan, success=False)
    report = checked(corridor, plan)
    assert not report.ok and [d.field for d in report.differences] == ["success"]
    assert "the file says success false, but the re-check accepts" in report.differences[0].message
    report = checked(corridor, dict(corridor_plan, gate=corridor_plan["gate"] * 2))
    assert [d.field for d in report.differences] == ["gate"]
    with pytest.raises(SpecError, match="reads plan format versions 1 to 3, got 99"):
        checked(corridor, dict(corridor_plan, format_version=99))
