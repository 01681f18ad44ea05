"""Problems whose only good-measurement regions are 4-6 standard deviations of the arriving belief wide, written
from docs/problem-format.md by a user outside the planner's code (tests/data/unseen/thin_fix/witnesses/witnesses.yaml):
each steered witness holds under the planned allocation, fails at the fixed reference gate, and keeps its
promise in the realistic closed loop."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import yaml
from helpers import DATA

from simba_cli.check.montecarlo import monte_carlo
from simba_cli.planning.waypoints import steer_plan
from simba_cli.problem.loader import load_problem

FOLDER = DATA / "unseen" / "thin_fix"
WITNESSES = yaml.safe_load((FOLDER / "witnesses" / "witnesses.yaml").read_text())


def _with_gate(problem, gate: float | None):
    """The problem with `gate` fixed as its file's measurement_noise.gate (None: the reference gate)."""
    return replace(problem, noise=replace(problem.noise, gate=gate or problem.noise.gate, budget=None))


def _steered(problem, witness):
    return steer_plan(
        problem,
        problem.formula(witness["formula"]),
        witness["waypoints"],
        tolerance=witness["tolerance"],
        hold=witness["hold"],
    )


def test_the_set_is_varied():
    problems = [load_problem(FOLDER / name) for name in WITNESSES]
    assert len(problems) >= 4
    assert {p.dim for p in problems} == {2, 3}
    assert all(p.noise.budget is not None for p in problems)  # none fixes its gate


@pytest.mark.parametrize("name", sorted(WITNESSES))
def test_the_witness_holds_under_the_allocation_and_not_at_the_fixed_gate(name):
    problem, witness = load_problem(FOLDER / name), WITNESSES[name]
    assert not _steered(_with_gate(problem, None), witness).success
    assert _steered(_with_gate(problem, witness["smallest_gate"]), witness).success
    steered = _steered(problem, witness)
    assert steered.success == witness.get("allocated", True), steered.reason
    if steered.success:
        assert 0 < steered.verification.risk[-1] <= problem.noise.budget


@pytest.mark.parametrize("name", sorted(WITNESSES))
def test_the_witness_keeps_its_promise_in_the_realistic_loop(name):
    problem, witness = load_problem(FOLDER / name), WITNESSES[name]
    if not witness.get("allocated", True):
        problem = _with_gate(problem, witness["smallest_gate"])
    steered = _steered(problem, witness)
    report = monte_carlo(problem, steered, 2000, np.random.default_rng(5))
    assert report.ok, [(c.k, str(c.atom), c.probability, c.bound) for c in report.violations]
