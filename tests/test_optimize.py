"""Anytime improvement (docs/optimize.md): the cost only falls, every returned plan holds as a first plan does (re-
checked, executed without violation), a shortcut that breaks the task is refused, and the cost reaches the plan
file, the bench's columns and the OMPL log's progress properties."""

from __future__ import annotations

import numpy as np
import pytest

from simba_cli.check import monte_carlo, verify_plan
from simba_cli.io.bench import TrialRecord, ompl_log_text
from simba_cli.io.plan import plan_document, stored_plan
from simba_cli.planning import plan
from simba_cli.planning.cost import plan_cost
from simba_cli.planning.optimize import Improvement


def _optimized(problem, formula: str, seconds: float, cost: str = "steps"):
    options = problem.planner.model_copy(update={"optimize": True, "optimize_time": seconds, "cost": cost})
    return plan(problem, formula, seed=0, options=options, max_iterations=60)


@pytest.fixture(scope="module")
def improved(underwater):
    result = _optimized(underwater, underwater.formula("phi1"), 5.0)
    assert result.success
    return result


def test_the_cost_only_falls_and_the_plan_holds(underwater, improved):
    curve = improved.cost
    assert curve.objective == "steps" and curve.candidates > 0
    assert curve.value <= curve.first
    times = [t for t, _ in curve.history]
    costs = [c for _, c in curve.history]
    assert times == sorted(times) and costs == sorted(costs, reverse=True)
    assert len(set(costs)) == len(costs), "each entry of the curve is an improvement"
    assert curve.value == costs[-1] == len(improved.nominal_controls)
    again = verify_plan(
        underwater, underwater.formula("phi1"), improved.nominal_controls, gates=improved.verification.gates
    )
    assert again.accepting
    assert improved.mission is not None and improved.mission.probability > 0.0


def test_an_improved_plan_holds_in_execution(underwater, improved):
    report = monte_carlo(underwater, improved, 2000, 5)
    assert not report.violations


def test_an_improved_plan_is_written_with_its_curve_and_first_path(underwater, improved):
    from simba_cli.errors import SpecError
    from simba_cli.viz.plot import draw_problem

    document = plan_document(improved, underwater)
    assert document["cost"]["value"] == improved.cost.value
    assert document["cost"]["history"][0][1] == improved.cost.first
    stored = stored_plan(underwater, document)
    assert stored.first_path is not None and len(stored.first_path) == improved.cost.first + 1
    assert len(stored.first_path) > len(stored.means), "the first plan was longer"
    labels = [h.get_label() for h in draw_problem(underwater, stored).legends[0].legend_handles]
    assert f"first plan ({improved.cost.first:g} steps)" in labels
    document["cost"]["first_path"] = [[1.0, 2.0, 3.0]]
    with pytest.raises(SpecError, match="cost.first_path"):
        stored_plan(underwater, document)


def test_a_shortcut_that_breaks_the_task_is_refused(underwater):
    first = plan(underwater, underwater.formula("phi2"), seed=0, max_iterations=60)
    assert first.success
    run = Improvement(underwater, underwater.formula("phi2"), first, "steps", np.random.default_rng(0))
    N = len(first.nominal_controls)

    # straight from the start to the final state: it skips a and crosses the cave's ceiling
    def origin(m):
        return (np.arange(m) * N) // m

    straight = next((c, m) for m in range(N // 4, N) if (c := run._connection(0, N, origin(m))) is not None)
    assert len(straight[0]) < N
    assert not run._holds(straight[0], 0, N, origin(straight[1]))
    assert run.best is first and run.best_cost == N and run.tried == 1


def test_a_connection_reaches_the_state_it_replaces(underwater):
    from simba_cli.planning.optimize import connect

    system = underwater.system
    rng = np.random.default_rng(2)
    start, end = rng.normal(size=system.n), rng.normal(size=system.n)
    u = connect(system.A, system.B, start, end, 12)
    x = start
    for step in u:
        x = system.A @ x + system.B @ step
    np.testing.assert_allclose(x, end, atol=1e-8)


def test_a_connection_passes_its_positions_on_the_way(underwater):
    from simba_cli.planning.optimize import connect_through

    system = underwater.system
    rng = np.random.default_rng(3)
    start, end = rng.normal(size=system.n), rng.normal(size=system.n)
    rows = np.eye(system.n)[list(system.position)]
    middle = rng.normal(size=len(system.position))
    u = connect_through(system.A, system.B, start, 20, [(7, rows, middle), (20, np.eye(system.n), end)])
    x, path = start, []
    for step in u:
        x = system.A @ x + system.B @ step
        path.append(x)
    np.testing.assert_allclose(path[6][list(system.position)], middle, atol=1e-8)
    np.testing.assert_allclose(path[-1], end, atol=1e-8)


def test_a_re_timing_drives_the_same_course_in_fewer_steps(underwater):
    first = plan(underwater, underwater.formula("phi1"), seed=0, max_iterations=60)
    assert first.success
    run = Improvement(underwater, underwater.formula("phi1"), first, "steps", np.random.default_rng(1))
    for _ in range(40):
        run._retime()
    assert run.best_cost < len(first.nominal_controls)
    again = verify_plan(
        underwater, underwater.formula("phi1"), run.best.nominal_controls, gates=run.best.verification.gates
    )
    assert again.accepting
    old = first.verification.means[:, list(underwater.system.position)]
    new = run.best.verification.means[:, list(underwater.system.position)]
    # every new position lies near the old course (a re-timing is not a shortcut)
    gaps = np.linalg.norm(new[:, None, :] - old[None, :, :], axis=2).min(axis=1)
    assert np.median(gaps) < 0.01 * np.linalg.norm(np.ptp(old, axis=0))


def test_without_optimize_the_cost_is_recorded(corridor):
    result = plan(corridor, corridor.formula("reach"), seed=0, max_iterations=20)
    curve = result.cost
    assert curve.candidates == 0 and curve.first == curve.value == len(result.nominal_controls)
    assert len(curve.history) == 1


@pytest.mark.parametrize("cost", ["length", "effort", "risk"])
def test_every_objective_measures_the_plan(corridor, cost):
    result = plan(corridor, corridor.formula("reach"), seed=0, max_iterations=20)
    value = plan_cost(result.verification, corridor.system.position, cost)
    assert value >= 0.0 and np.isfinite(value)
    if cost == "length":
        steps = np.diff(result.verification.means[:, corridor.system.position], axis=0)
        assert value == pytest.approx(np.linalg.norm(steps, axis=1).sum())


def test_the_ompl_log_has_the_best_cost_over_time():
    record = TrialRecord(
        "p", "f", "sba-simba", 0, 1, True, 2.0, 1, 10, 0, 5, first_cost=9.0, plan_cost=7.0, cost_history="0.5:9 1.5:7"
    )
    assert record.cost_curve == [(0.5, 9.0), (1.5, 7.0)]
    text = ompl_log_text(
        experiment="e",
        version="0",
        hostname="h",
        date="d",
        setup="s",
        cpuinfo="c",
        seed=0,
        time_limit=2.0,
        total_time=2.0,
        runs={"sba-simba": [record]},
    )
    assert "2 progress properties for each run\ntime REAL\nbest cost REAL\n1 runs\n0.5,9.0,;1.5,7.0,;\n." in text
