"""Infeasibility said early (`planning.feasibility`): a literal the task needs that no reachable belief can hold
stops `plan` and `steer` before any search, naming the literal and the numbers; it is never said of a task that
can be done, and the ceiling it computes is never below a bound a plan reaches."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from helpers import PROBLEMS, corridor_doc, formulas, write_doc
from hypothesis import HealthCheck, assume, given, settings
from ltlf_reference import all_traces, satisfies
from scipy.special import ndtr

from simba_cli.belief import initial_belief
from simba_cli.check import verify_plan
from simba_cli.cli import main
from simba_cli.exits import EXIT_FAILED
from simba_cli.logic import build_dfa, problem_dfa, read_problem, to_nnf, unsatisfiable
from simba_cli.planning import plan
from simba_cli.planning.feasibility import (
    literal_ceilings,
    start_state,
    unreachable_literals,
    unreachable_notes,
    unreachable_reason,
)
from simba_cli.planning.planner import StopReason
from simba_cli.planning.waypoints import steer_plan, waypoint_controls
from simba_cli.problem.compiled import Atom
from simba_cli.problem.loader import load_problem

TASK = "G !wall & F goal"
WAYPOINTS = [(5, 5), (8, 10), (12, 10), (17, 10)]  # the corridor's beacon, the gap, the goal's centre
Q_Y = 0.1  # the process noise's variance of the lateral position per step


def _thin(half_height: float = 0.5, **changes) -> dict:
    """The corridor with a process noise ten times larger across the goal than along it and a goal of the given
    half-height: too thin for Q at 0.95 at half-height 0.5 (Phi(0.5 / sqrt(0.1)) < 0.95), though the smallest
    spread of any belief, in its narrowest direction, is below the goal's inscribed radius over Phi^-1(0.95),
    so the isotropic check of `logic.unsatisfiable` lets it through."""
    return corridor_doc(
        system__Q={"diag": [0.0005, Q_Y, 0.001, 0.001]},
        regions__goal={"box": [[15, 19], [10 - half_height, 10 + half_height]]},
        **changes,
    )


def _mark() -> dict:
    """The corridor with a 0.2 m goal mark and a start known to 1 mm: the start's own spread is tiny, so the
    isotropic check lets the task through, but after a few steps no belief is tight enough for the mark."""
    return corridor_doc(
        regions__goal={"box": [[16.9, 17.1], [9.9, 10.1]]},
        initial_belief__covariance={"diag": [1e-6, 1e-6, 1e-6, 1e-6]},
    )


INFEASIBLE = {"thin": _thin, "mark": _mark}


@pytest.fixture(params=sorted(INFEASIBLE))
def infeasible(request, tmp_path):
    return write_doc(tmp_path, INFEASIBLE[request.param]())


def test_plan_says_at_once_which_literal_no_belief_can_hold(infeasible):
    problem = load_problem(infeasible)
    assert unsatisfiable(problem, TASK) is None  # the automaton's check does not see it
    result = plan(problem, TASK, max_iterations=50)
    assert not result.success and result.unsatisfiable and not result.has_steps
    assert result.stop is StopReason.LITERAL_UNREACHABLE
    assert result.stats.iterations == 0 and result.stats.belief_tree_size <= 1
    assert result.reason.startswith("the task needs goal (P(inside goal) >= 0.95) at some step after the start")
    assert "no belief the system can reach holds it" in result.reason
    assert "the best bound anywhere in goal is 0." in result.reason
    steered = steer_plan(problem, TASK, WAYPOINTS)
    assert not steered.success and steered.unsatisfiable and steered.stop is StopReason.LITERAL_UNREACHABLE
    assert steered.reason == result.reason


def test_the_numbers_are_the_floor_and_the_ceiling(tmp_path):
    """The ceiling is at most what Q alone allows across the goal, and the floor of the lateral std at least
    Q's; both enter the message."""
    problem = load_problem(write_doc(tmp_path, _thin()))
    dfa, _ = problem_dfa(problem, TASK)
    (found,) = unreachable_literals(problem, dfa)
    assert found.atom == Atom("goal") and found.threshold == 0.95 and found.region == "goal"
    assert 0.5 <= found.best <= ndtr(0.5 / np.sqrt(Q_Y)) < 0.95
    assert found.std[1] >= np.sqrt(Q_Y) * (1 - 1e-6) and found.std[0] < found.std[1]
    assert found.first_step is not None and found.first_step > 1  # the goal is 14 m from the start
    reason = unreachable_reason(problem, dfa)
    assert reason is not None and f"{found.std[0]:.3g} x {found.std[1]:.3g}" in reason
    assert f"from step {found.first_step} on" in reason


def test_a_literal_the_start_holds_is_not_needed_later(tmp_path):
    """A start inside the thin goal, known to 1 mm, holds `goal` at step 0: `F goal` is done at once, while
    `X goal` needs it after a step, which no belief can give."""
    doc = _thin(initial_belief__mean=[17.0, 10.0, 0, 0], initial_belief__covariance={"diag": [1e-6] * 4})
    problem = load_problem(write_doc(tmp_path, doc))
    assert plan(problem, "F goal", max_iterations=5).success
    result = plan(problem, "X goal", max_iterations=5)
    assert result.stop is StopReason.LITERAL_UNREACHABLE and "the task needs goal" in result.reason
    assert plan(problem, "X goal | X !goal", max_iterations=5).stop is not StopReason.LITERAL_UNREACHABLE


def test_the_command_line_prints_the_reason_and_exits_as_a_failed_plan(infeasible, tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", str(infeasible), "-o", str(out), "--write-partial"]) == EXIT_FAILED
    text = " ".join(capsys.readouterr().out.split())
    assert text.startswith("no plan: the task needs goal (P(inside goal) >= 0.95)") and not out.exists()
    assert main(["plan", str(infeasible), "--json"]) == EXIT_FAILED
    summary = json.loads(capsys.readouterr().out)
    assert summary["success"] is False and summary["stop"] == "literal_unreachable"
    assert summary["reason"].startswith("the task needs goal")
    assert main(["plan", str(infeasible), "-q"]) == EXIT_FAILED
    assert "the task needs goal" in " ".join(capsys.readouterr().err.split())
    assert main(["steer", str(infeasible), "--via", "17,10"]) == EXIT_FAILED
    assert "plan fails: the task needs goal" in " ".join(capsys.readouterr().out.split())


def test_info_notes_each_formula_that_cannot_be_done(infeasible, capsys):
    assert main(["info", str(infeasible)]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "note: formula reach cannot be done: the task needs goal (P(inside goal) >= 0.95)" in text
    assert main(["info", str(infeasible), "--json"]) == 0
    notes = json.loads(capsys.readouterr().out)["notes"]
    assert sum(note.startswith("formula reach cannot be done: the task needs goal") for note in notes) == 1


SHIPPED = sorted([*PROBLEMS.glob("*.yaml"), *(PROBLEMS / "suite").glob("*.yaml")])


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_no_shipped_task_is_called_infeasible(path):
    problem = read_problem(path)
    for text in problem.formulas.values():
        dfa, _ = problem_dfa(problem, text)
        assert start_state(problem, dfa) is not None
        assert unreachable_literals(problem, dfa) == (), text
    assert unreachable_notes(problem) == []


def _reached(problem) -> float:
    """The best bound on P(inside goal) after a step of the beliefs steered to the goal's centre and held there
    for 30 steps (not a plan where the goal cannot hold: its beliefs all the same)."""
    dfa, _ = problem_dfa(problem, TASK)
    controls = waypoint_controls(problem, WAYPOINTS, hold=30)
    check = verify_plan(problem, dfa, controls, initial_belief(problem))
    assert len(check.means) == len(controls) + 1 > 30
    return float(check.p_in[1:, list(check.propositions).index("goal")].max())


@pytest.mark.parametrize("half_height", [0.5, 0.8, 1.0, 1.3])
def test_the_ceiling_is_never_below_a_reached_bound(tmp_path, half_height):
    """Held at the goal's centre, where the belief settles at the tightest the noise map allows (one R
    everywhere, the best), the goal's bound comes near its ceiling but never above it; nor does a found plan's."""
    doc = _thin(half_height)
    doc["measurement_noise"] = {"default": {"diag": [0.05, 0.05, 0.01, 0.01]}}
    problem = load_problem(write_doc(tmp_path, doc))
    ceiling = literal_ceilings(problem, [Atom("goal")])[Atom("goal")]
    assert ceiling.best < 1.0  # a ceiling with something to say
    assert 0.5 < _reached(problem) <= ceiling.best
    if half_height >= 1.3:
        found = plan(problem, TASK, seed=0, max_iterations=10)
        assert found.success
        bounds = found.bounds[0][1:, list(found.verification.propositions).index("goal")]
        assert 0.95 <= bounds.max() <= ceiling.best


def test_the_ceiling_bounds_the_paper_rule_and_a_moving_start_too(tmp_path):
    """The same under the paper's noise rule with the beacon's better R, from a start already moving."""
    doc = _thin(1.0, initial_belief__mean=[3.0, 3.0, 1.0, 0.5])
    doc["measurement_noise"]["rule"] = "paper"
    problem = load_problem(write_doc(tmp_path, doc))
    ceiling = literal_ceilings(problem, [Atom("goal")])[Atom("goal")]
    assert 0.5 < _reached(problem) <= ceiling.best < 1.0


@pytest.mark.parametrize(
    "formula, needed",
    [
        ("F a", {"a"}),
        ("F a | F b", set()),
        ("F a & F b", {"a", "b"}),
        ("G !o & F (a & F b)", {"a", "b", "!o"}),
        ("a U b", {"b"}),
        ("G a", {"a"}),
        ("X X a", {"a"}),
        ("true", set()),
    ],
)
def test_needed_atoms_are_read_by_every_accepting_run(formula, needed):
    """From the state after a first symbol that holds nothing (so `G a` is already lost: nothing is needed
    from a state without an accepting run)."""
    dfa = build_dfa(formula)
    q = dfa.step(dfa.initial, set())
    alive = q != dfa.sink and q not in dfa.accepting
    assert {str(a) for a in dfa.needed_atoms(q)} == (needed if alive else set())


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(("p", "q")))
def test_needed_atoms_agree_with_the_reference_semantics(f):
    """After each first symbol s0, an atom is needed iff some trace s0 s1 ... satisfies the formula (by the
    reference evaluator) and every such trace holds the atom at some step after s0. A shortest trace that avoids
    an atom visits no DFA state twice, so traces as long as the DFA has states suffice."""
    dfa = build_dfa(f)
    assume(dfa.num_states <= 4)
    index = {atom: i for i, atom in enumerate(dfa.atoms)}
    choices = [(Atom(p, True), Atom(p, False), None) for p in ("p", "q")]
    symbols = sorted({dfa.bits([a for a in c if a is not None]) for c in itertools.product(*choices)})

    def bit_of(name, positive):
        return 1 << index[Atom(name, positive)] if Atom(name, positive) in index else 0

    nnf = to_nnf(f)
    good = []
    for n in range(1, dfa.num_states + 1):
        traces = all_traces(symbols, n)
        good += [trace for trace in traces[satisfies(nnf, traces, bit_of, False)]]
    for s0 in symbols:
        runs = [trace[1:] for trace in good if trace[0] == s0]
        expected = {atom for atom, j in index.items() if runs and all((run >> j & 1).any() for run in runs)}
        assert set(dfa.needed_atoms(dfa.step_bits(dfa.initial, s0))) == expected, (str(f), s0)
