"""The certified mission bound (docs/mission.md): it holds against brute-force Monte Carlo of the execution model
it is proved for, Hunter's chain is never looser than Boole's sum, it relies on what the formula needs, and
`plan(mission=P)` returns only a plan certified at P."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from simba_cli.bench.stats import summarize_group
from simba_cli.check import check_plan, monte_carlo
from simba_cli.check.mission import _cheapest_trace, _rectangle
from simba_cli.errors import SpecError
from simba_cli.io.bench import TrialRecord
from simba_cli.io.plan import plan_document, stored_plan
from simba_cli.logic import build_dfa
from simba_cli.planning import plan
from simba_cli.planning.planner import StopReason


@pytest.fixture(scope="module")
def underwater_plan(underwater):
    result = plan(underwater, underwater.formula("phi1"), seed=1, max_iterations=60)
    assert result.success
    return result


def test_bound_holds_against_brute_force_monte_carlo(underwater, underwater_plan):
    """In the theorem's execution model (a robot that degrades unplanned fixes: filter noise `plan`) the runs
    whose trace satisfies the formula are at least the bound, beyond sampling error; the bound is not vacuous."""
    bound = underwater_plan.mission
    assert bound is not None and 0.3 < bound.probability < 1.0
    report = monte_carlo(underwater, underwater_plan, 4000, 7, "plan")
    assert report.satisfied_interval[1] >= bound.probability


def test_hunter_is_never_looser_than_boole(corridor, underwater_plan):
    corridor_result = plan(corridor, corridor.formula("via_beacon"), seed=2, max_iterations=4)
    for result in (underwater_plan, corridor_result):
        bound = result.mission
        assert bound.failure <= bound.boole + 1e-15
        assert bound.probability >= bound.boole_probability
        assert bound.probability == pytest.approx(1.0 - bound.failure - bound.risk)


def test_hunter_is_tighter_than_boole_where_steps_correlate(underwater_plan):
    """G !o over hundreds of steps: Boole's sum counts every step's tail, the chain only the new part."""
    bound = underwater_plan.mission
    assert bound.failure < 0.8 * bound.boole


def test_an_eventually_literal_is_relied_on_once_and_the_globally_one_everywhere(underwater_plan):
    bound = underwater_plan.mission
    steps = len(underwater_plan.verification.means)
    relied = [k for k, atom in bound.relied if atom == "a"]
    assert len(relied) == 1
    assert sorted(k for k, atom in bound.relied if atom == "!o") == list(range(bound.last_step + 1))
    assert bound.last_step <= steps - 1


def test_rectangle_probability_matches_scipy():
    rng = np.random.default_rng(3)
    for _ in range(20):
        l1, l2 = rng.normal(size=2)
        h1, h2 = l1 + rng.uniform(0.1, 3.0), l2 + rng.uniform(0.1, 3.0)
        rho = rng.uniform(-0.95, 0.95)
        value = _rectangle(*(np.array([x]) for x in (l1, h1, l2, h2, rho)))[0]
        cov = [[1.0, rho], [rho, 1.0]]
        expected = multivariate_normal.cdf([h1, h2], lower_limit=[l1, l2], cov=cov, abseps=1e-10, releps=1e-10)
        assert value == pytest.approx(expected, abs=1e-7)
    assert _rectangle(*(np.array([x]) for x in (1.0, np.inf, 2.0, np.inf, 0.5)))[0] == pytest.approx(
        multivariate_normal.cdf([-1.0, -2.0], cov=[[1, 0.5], [0.5, 1]]), abs=1e-7
    )


def _shortest_over_every_symbol(dfa, available, cost, risk) -> float:
    """The trace search's optimum by brute force: every (state, subset of the label) pair at every step."""
    steps, atoms = available.shape
    dist = {dfa.initial: 0.0}
    best = np.inf
    for k in range(steps):
        label = sum(1 << i for i in range(atoms) if available[k, i])
        after: dict[int, float] = {}
        for q, d in dist.items():
            for bits in range(1 << atoms):
                succ = int(dfa.table[q, bits])
                if bits & ~label or succ < 0:
                    continue
                value = d + sum(float(cost[k, i]) for i in range(atoms) if bits >> i & 1)
                after[succ] = min(after.get(succ, np.inf), value)
        dist = after
        for q, d in dist.items():
            if _accepts_after(dfa, q, steps - 1 - k):
                best = min(best, d + float(risk[k]))
    return best


def _accepts_after(dfa, q: int, empties: int) -> bool:
    """Whether reading `empties` empty symbols from state q ends in an accepting state."""
    for _ in range(empties):
        q = int(dfa.table[q, 0])
        if q < 0:
            return False
    return bool(dfa.accepting_mask[q])


@pytest.mark.parametrize("formula", ["G !o & F a & F b", "(!a U b) & F c", "F (a & F (b & F c)) & G !o"])
def test_the_cheapest_trace_is_the_shortest_path_over_every_symbol(formula):
    dfa = build_dfa(formula)
    rng = np.random.default_rng(7)
    steps, atoms = 12, len(dfa.atoms)
    for _ in range(5):
        available = rng.random((steps, atoms)) < 0.7
        cost = np.where(rng.random((steps, atoms)) < 0.3, 0.0, rng.exponential(0.01, (steps, atoms)))
        risk = np.cumsum(rng.exponential(0.002, steps))
        chosen = _cheapest_trace(dfa, available, cost, risk)
        expected = _shortest_over_every_symbol(dfa, available, cost, risk)
        if not np.isfinite(expected):
            assert np.array_equal(chosen, available)
            continue
        assert not (chosen & ~available).any()
        runs, q = [], dfa.initial
        for k in range(steps):
            q = int(dfa.table[q, sum(1 << i for i in range(atoms) if chosen[k, i])])
            runs.append(q)
        relied = np.flatnonzero(chosen.any(axis=1))
        first = int(relied[-1]) if len(relied) else 0
        ends = [k for k in range(first, steps) if _accepts_after(dfa, runs[k], steps - 1 - k)]
        assert ends, "the chosen trace is accepted"
        value = float((cost * chosen).sum())
        assert value + float(risk[ends[0]]) == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_the_bound_is_recorded_and_rechecked(underwater, underwater_plan):
    document = plan_document(underwater_plan, underwater)
    assert document["mission"]["probability"] == pytest.approx(underwater_plan.mission.probability)
    assert document["mission"]["target"] is None
    report = check_plan(underwater, stored_plan(underwater, document))
    assert report.mission.probability == pytest.approx(underwater_plan.mission.probability, abs=1e-9)
    assert "mission >=" in report.summary and report.to_dict()["mission"]["probability"] > 0.3
    older = {key: value for key, value in document.items() if key != "mission"}
    assert stored_plan(underwater, older).mission is None


def test_the_recomputed_bound_ignores_a_tampered_record(underwater, underwater_plan):
    document = plan_document(underwater_plan, underwater)
    document["mission"]["probability"] = 0.999
    report = check_plan(underwater, stored_plan(underwater, document))
    assert report.mission.probability == pytest.approx(underwater_plan.mission.probability, abs=1e-9)


def test_a_mission_target_is_met_or_reported(corridor, underwater):
    met = plan(underwater, underwater.formula("phi1"), seed=0, time_limit=60, mission=0.9)
    assert met.success and met.mission.probability >= 0.9 and met.mission_target == 0.9
    # the plan holds the problem's own literals: it was re-checked on the untightened problem
    assert met.verification.accepting and met.verification.p_in.shape[1] == len(underwater.propositions)
    unmet = plan(corridor, corridor.formula("reach"), seed=0, max_iterations=1, mission=1.0 - 1e-9)
    assert not unmet.success and unmet.stop is StopReason.MISSION_UNMET and unmet.partial
    assert unmet.mission is not None and "certifies" in unmet.reason
    with pytest.raises(SpecError, match="mission"):
        plan(corridor, corridor.formula("reach"), mission=1.5)


def test_the_problem_file_sets_a_mission_target(corridor):
    wants = dataclasses.replace(corridor, mission_probability=0.99)
    result = plan(wants, corridor.formula("reach"), seed=0, max_iterations=4)
    assert result.mission_target == 0.99
    assert not result.success or result.mission.probability >= 0.99


def test_tightened_problem_scales_every_slack(corridor):
    tight = corridor.tightened(0.5)
    for name, prop in corridor.propositions.items():
        assert 1.0 - tight.propositions[name].probability == pytest.approx(0.5 * (1.0 - prop.probability))
    if corridor.noise.budget is not None:
        assert tight.noise.budget == pytest.approx(0.5 * corridor.noise.budget)
        assert tight.noise.gate == pytest.approx(0.5 * corridor.noise.gate)


def test_bench_rows_average_the_certified_bound():
    rows = [
        TrialRecord("p", "f", "sba-simba", i, i, True, 1.0, 1, 10, 0, 5, mission_bound=value)
        for i, value in enumerate((0.8, 0.9))
    ]
    rows.append(TrialRecord("p", "f", "sba-simba", 2, 2, False, 60.0, 9, 10, 0, None))
    assert summarize_group("p", "f", "sba-simba", rows, 60.0).mean_mission == pytest.approx(0.85)


def test_bench_plans_every_problem_for_its_mission_target(problems_dir):
    from simba_cli.bench.config import BenchConfig, prepare

    config = BenchConfig(problems=(problems_dir / "corridor.yaml",), planners=("sba-simba",), trials=1, mission=0.99)
    assert all(spec.problem.mission_probability == 0.99 for spec in prepare(config).trials)
    with pytest.raises(SpecError, match="mission"):
        prepare(dataclasses.replace(config, mission=1.0))
