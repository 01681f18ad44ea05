"""The planned allocation of the gated rule's risk (docs/noise-rules.md, "The planned allocation"): each step's
gate is a share of the budget left, the gates ride with the plan, and every consumer of a plan uses them."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
import yaml
from helpers import DATA

from simba_cli.belief import belief_model, initial_belief, propagate, propagate_batch
from simba_cli.belief.noise import ALLOCATION_SHARES, step_gates
from simba_cli.belief.propagation import Allowance
from simba_cli.check.compare import check_plan
from simba_cli.check.montecarlo import monte_carlo
from simba_cli.check.verify import verify_plan
from simba_cli.cli import main
from simba_cli.io.plan import load_plan, plan_document, stored_plan, write_plan
from simba_cli.planning import plan
from simba_cli.planning.waypoints import steer_plan
from simba_cli.problem.loader import load_problem

LIGHTHOUSE = DATA / "unseen" / "thin_fix" / "lighthouse_gap.yaml"
# the lighthouse strip's centre (dwelling there gets the fix), the gap, the basin
LIGHTHOUSE_WAYPOINTS = [(20, 20.5), (20, 15), (20, 10.5)]
LIGHTHOUSE_DWELL = [6, 0, 0]


@pytest.fixture(scope="module")
def lighthouse():
    return load_problem(LIGHTHOUSE)


def _fixed(problem, gate: float):
    """The problem with a gate fixed in its file (no budget): the rule before the allocation."""
    return replace(problem, noise=replace(problem.noise, gate=gate, budget=None))


def test_a_file_without_a_gate_plans_its_allocation_and_one_with_a_gate_fixes_it(lighthouse, tmp_path):
    assert lighthouse.noise.budget == pytest.approx(0.05) and lighthouse.noise.gate == pytest.approx(0.0025)
    doc = yaml.safe_load(LIGHTHOUSE.read_text())
    doc["measurement_noise"]["gate"] = 0.01
    path = tmp_path / "fixed.yaml"
    path.write_text(yaml.safe_dump(doc))
    fixed = load_problem(path)
    assert fixed.noise.budget is None and fixed.noise.gate == 0.01
    assert belief_model(fixed).noise.budget is None


def test_the_risk_of_any_shares_stays_within_the_budget(lighthouse):
    """However the shares fall, each step spends at most a share of what is left: rho never exceeds the budget."""
    model = belief_model(lighthouse)
    budget = model.noise.budget
    rng = np.random.default_rng(3)
    witness = steer_plan(
        lighthouse, lighthouse.formula("reach"), LIGHTHOUSE_WAYPOINTS, dwell=LIGHTHOUSE_DWELL
    ).nominal_controls
    controls = np.clip(witness + rng.normal(0, 0.2, (64, *witness.shape)), -1, 1)  # near the witness, in the strip
    shares = rng.choice([0.05, 0.5, 0.75, 1.0], size=64)
    batch = propagate_batch(model, initial_belief(lighthouse), controls, allowance=Allowance(shares=shares))
    assert np.all(batch.risk <= budget + 1e-12) and batch.risk.max() > 0
    before = np.concatenate([np.zeros((64, 1)), batch.risk[:, :-1]], axis=1)
    assert (batch.risk[:, -1] > 0.9 * budget).any()  # some rows spent most of it
    np.testing.assert_allclose(batch.gate, step_gates(model, shares[:, None], before), rtol=0, atol=1e-15)


def test_the_recorded_gates_reproduce_the_beliefs(lighthouse):
    """Propagating with a share, then again with the gates it recorded, gives the same beliefs bit for bit; with
    the problem's fixed gate instead, the strip is never counted on."""
    model = belief_model(lighthouse)
    controls = steer_plan(
        lighthouse, lighthouse.formula("reach"), LIGHTHOUSE_WAYPOINTS, dwell=LIGHTHOUSE_DWELL
    ).nominal_controls
    b0 = initial_belief(lighthouse)
    shared = propagate(model, b0, controls, share=ALLOCATION_SHARES[2])
    replayed = propagate(model, b0, controls, gates=shared.gate)
    for name in ("Sigma", "Lambda", "risk", "p_in", "p_out"):
        np.testing.assert_array_equal(getattr(shared, name), getattr(replayed, name))
    assert shared.risk[-1] > 0
    fixed = propagate(model, b0, controls)
    assert fixed.risk[-1] == 0 and np.all(fixed.gate == model.noise.gate)


def test_an_extension_that_buys_one_fix_charges_one_step_and_replays_from_its_gates(lighthouse):
    """A row with `once` set counts on the strip at its first step charged above the smallest share's gate only
    (its later gates are 0), so it charges less than the same share counting at every step; its recorded gates
    reproduce it."""
    model = belief_model(lighthouse)
    controls = steer_plan(
        lighthouse, lighthouse.formula("reach"), LIGHTHOUSE_WAYPOINTS, dwell=LIGHTHOUSE_DWELL
    ).nominal_controls
    b0 = initial_belief(lighthouse)
    share = np.full(2, ALLOCATION_SHARES[2])
    batch = propagate_batch(
        model, b0, np.stack([controls, controls]), allowance=Allowance(shares=share, once=np.array([False, True]))
    )
    charges = np.diff(batch.risk, axis=1, prepend=0.0)
    every, once = np.flatnonzero(charges[0] > 0), np.flatnonzero(charges[1] > 0)
    assert len(every) > 1 and len(once) == 1 and once[0] == every[0]
    assert charges[1, once[0]] > step_gates(model, ALLOCATION_SHARES[0], 0.0)
    assert np.all(batch.gate[1, once[0] + 1 :] == 0) and np.all(batch.gate[0] > 0)
    assert 0 < batch.risk[1, -1] < batch.risk[0, -1]
    replayed = propagate(model, b0, controls, gates=batch.gate[1])
    for name in ("Sigma", "Lambda", "risk"):
        np.testing.assert_allclose(getattr(replayed, name), getattr(batch, name)[1], rtol=1e-12, atol=1e-15)


def test_a_charge_the_smallest_share_pays_does_not_spend_the_one_fix(problems_dir):
    """An auv at rest deep inside its velocity-lock region is charged at most rounding-level risk per step: a row
    with `once` set keeps counting on the lock at its share, exactly as the row without."""
    auv = load_problem(problems_dir / "suite" / "auv.yaml")
    model = belief_model(auv)
    allowance = Allowance(shares=np.full(2, ALLOCATION_SHARES[-1]), once=np.array([False, True]))
    batch = propagate_batch(model, initial_belief(auv), np.zeros((2, 20, 3)), allowance=allowance)
    charges = np.diff(batch.risk, axis=1, prepend=0.0)
    assert np.all(charges <= step_gates(model, ALLOCATION_SHARES[0], batch.risk))
    np.testing.assert_array_equal(batch.gate[1], batch.gate[0])
    assert np.all(batch.gate[1] > 0)
    np.testing.assert_array_equal(batch.Sigma[1], batch.Sigma[0])


def test_a_steered_witness_holds_under_the_allocation_and_fails_at_the_fixed_gate(lighthouse, tmp_path):
    formula = lighthouse.formula("reach")
    steered = steer_plan(lighthouse, formula, LIGHTHOUSE_WAYPOINTS, dwell=LIGHTHOUSE_DWELL)
    assert steered.success, steered.reason
    assert 0 < steered.verification.risk[-1] <= lighthouse.noise.budget
    assert np.all(steered.gates > lighthouse.noise.gate)  # a share above the smallest made it hold
    old = steer_plan(_fixed(lighthouse, lighthouse.noise.gate), formula, LIGHTHOUSE_WAYPOINTS, dwell=LIGHTHOUSE_DWELL)
    assert not old.success and "!wall" in old.reason
    # the file carries the gates, and the re-check from the file alone uses them
    path = write_plan(steered, lighthouse, tmp_path / "w.json")
    doc = json.loads(path.read_text())
    assert doc["format_version"] == 3 and doc["steps"][0]["gate"] is None
    gates = [step["gate"] for step in doc["steps"][1:]]
    np.testing.assert_array_equal(gates, steered.gates)
    report = check_plan(lighthouse, load_plan(path, lighthouse))
    assert report.ok and not report.differences
    assert not verify_plan(lighthouse, formula, steered.nominal_controls).accepting  # without its gates it fails


def test_the_promise_survives_execution_under_the_allocation(lighthouse):
    """The execution model (unplanned fixes degraded to the planned R) and the realistic filter: every claimed
    literal holds within sampling error in 3,000 runs of the steered witness."""
    steered = steer_plan(lighthouse, lighthouse.formula("reach"), LIGHTHOUSE_WAYPOINTS, dwell=LIGHTHOUSE_DWELL)
    model = monte_carlo(lighthouse, steered, 3000, np.random.default_rng(11), filter_noise="plan")
    assert model.ok and not [c for c in model.literals if c.high < c.bound]  # the model's own bounds hold
    realistic = monte_carlo(lighthouse, steered, 3000, np.random.default_rng(12), filter_noise="true")
    assert realistic.ok, [(c.k, str(c.atom), c.probability, c.bound) for c in realistic.violations]


def test_the_search_spends_risk_where_the_fixed_gate_finds_nothing(lighthouse):
    """The first iteration extends at the reference gate, as a fixed gate does; the next ones spend shares."""
    formula = lighthouse.formula("reach")
    found = plan(lighthouse, formula, seed=0, max_iterations=3)
    assert found.success, found.reason
    assert found.verification.risk[-1] > 0 and len(set(found.gates.tolist())) > 1
    old = plan(_fixed(lighthouse, lighthouse.noise.gate), formula, seed=0, max_iterations=3)
    assert not old.success


def test_a_run_solved_at_the_reference_gate_is_the_fixed_gates_run(corridor):
    """Risk is spent only after an iteration without a plan: a run that the first iteration solves is, bit for
    bit, the run of the same problem with its reference gate fixed."""
    formula = corridor.formula("reach")
    planned = plan(corridor, formula, seed=2, max_iterations=4)
    fixed = plan(_fixed(corridor, corridor.noise.gate), formula, seed=2, max_iterations=4)
    assert planned.success and planned.stats.iterations == 1
    np.testing.assert_array_equal(planned.nominal_controls, fixed.nominal_controls)
    np.testing.assert_array_equal(planned.gates, fixed.gates)
    assert planned.stats.belief_tree_size == fixed.stats.belief_tree_size


def test_a_fixed_gate_plans_as_before(corridor):
    """A problem whose file sets the gate: every recorded gate is that gate."""
    fixed = _fixed(corridor, 0.004)
    found = plan(fixed, fixed.formula("reach"), seed=1, max_iterations=5)
    assert found.success and np.all(found.gates == 0.004)
    document = plan_document(found, fixed)
    assert {step["gate"] for step in document["steps"][1:]} == {0.004}


def test_a_format_2_plan_is_read_with_the_file_gate_at_every_step(corridor, corridor_plan):
    doc = dict(corridor_plan, format_version=2)
    doc["steps"] = [{key: value for key, value in step.items() if key != "gate"} for step in doc["steps"]]
    stored = stored_plan(corridor, doc)
    assert np.all(stored.gates == doc["gate"]) and len(stored.gates) == len(doc["steps"]) - 1
    assert check_plan(corridor, stored).accepting


def test_the_failure_report_says_when_the_risk_ran_out(lighthouse):
    """With thresholds of 0.988 the budget is 0.012: branches that count on the strip spend most of it, and the
    wall's literal after it is cut by the risk they were charged."""
    tight = replace(
        lighthouse,
        propositions={name: replace(p, probability=0.988) for name, p in lighthouse.propositions.items()},
        noise=replace(lighthouse.noise, budget=0.012, gate=0.012 / 20),
    )
    options = tight.planner.model_copy(update=dict(search_expansions=1500))
    result = plan(tight, tight.formula("reach"), seed=0, max_iterations=3, options=options)
    assert not result.success and result.report is not None
    assert any(s.by_risk > 0 and 0 < s.risk_charged <= 0.012 for s in result.report.blocked)
    assert "the risk ran out" in result.report.text


def test_plan_and_check_on_the_command_line(tmp_path, capsys):
    out = tmp_path / "p.json"
    assert main(["plan", str(LIGHTHOUSE), "--seed", "0", "--max-iterations", "3", "-o", str(out)]) == 0
    assert main(["check", str(LIGHTHOUSE), str(out), "--monte-carlo", "500", "--seed", "1"]) == 0
    assert "VIOLATION" not in capsys.readouterr().out


@pytest.mark.parametrize("restart_after, max_iterations, restarts", [(2, 6, 2), (1, 7, 3), (4, 6, 1), (0, 6, 0)])
def test_a_search_that_spends_without_progress_restarts_from_the_root(
    lighthouse, restart_after, max_iterations, restarts
):
    """With one expansion per iteration no vertex comes closer to acceptance: the first iteration (at the reference
    gate) starts the spending and counts as the first without progress; after `restart_after` of them in a row the
    search drops its tree, and each restart doubles the count the next one waits for (1, 2, 4: restarts after
    iterations 1, 3 and 7). A fixed gate never spends, so it never restarts."""
    options = lighthouse.planner.model_copy(
        update=dict(search_expansions=1, guide_expansions=1, batch_size=1, restart_after=restart_after)
    )
    formula = lighthouse.formula("reach")
    run = plan(lighthouse, formula, seed=0, max_iterations=max_iterations, options=options)
    assert not run.success and run.stats.iterations == max_iterations and run.stats.restarts == restarts
    again = plan(lighthouse, formula, seed=0, max_iterations=max_iterations, options=options)
    assert again.stats.restarts == restarts and again.stats.belief_tree_size == run.stats.belief_tree_size
    fixed = plan(_fixed(lighthouse, 0.01), formula, seed=0, max_iterations=6, options=options)
    assert fixed.stats.restarts == 0
