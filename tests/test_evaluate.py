"""The direct LTLf trace evaluator agrees with the tests' brute-force oracle and with the DFA."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import formulas
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ltlf_reference import satisfies as reference

from simba_cli.logic import build_dfa, to_nnf
from simba_cli.logic.evaluate import satisfies
from simba_cli.problem.compiled import Atom

PROPS = ("p", "q")
ATOMS = [Atom(p, inside) for p in PROPS for inside in (True, False)]
# a belief symbol holds at most one of `p` and `!p` (p > 0.5)
SYMBOLS = [
    frozenset(a for a, on in zip(ATOMS, bits, strict=True) if on)
    for bits in np.ndindex(2, 2, 2, 2)
    if not (bits[0] and bits[1]) and not (bits[2] and bits[3])
]


def _bit(atom: Atom) -> int:
    return 1 << ATOMS.index(atom)


def _encode(trace) -> np.ndarray:
    return np.array([[sum(_bit(a) for a in s) for s in trace]], dtype=np.int64)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(PROPS), st.lists(st.sampled_from(SYMBOLS), min_size=1, max_size=7))
def test_agrees_with_reference_and_dfa(f, trace):
    expected = bool(reference(to_nnf(f), _encode(trace), lambda name, pos: _bit(Atom(name, pos)), classical=False)[0])
    assert satisfies(f, trace) == expected
    assert build_dfa(f).accepts(trace) == expected


@pytest.mark.parametrize(
    "text, trace, expected",
    [
        ("X true", [set()], False),  # strong next fails at the last position
        ("N false", [set()], True),  # weak next holds there
        ("G !o & F a", [{Atom("o", False)}, {Atom("o", False), Atom("a")}], True),
        ("G !o & F a", [{Atom("o", False)}, {Atom("a")}], False),  # `!o` not claimed at step 1
        ("a U b", [{Atom("a")}, {Atom("a")}], False),
        ("a W b", [{Atom("a")}, {Atom("a")}], True),
    ],
)
def test_definitions(text, trace, expected):
    assert satisfies(text, [frozenset(s) for s in trace]) is expected


def test_empty_trace_is_refused():
    with pytest.raises(ValueError):
        satisfies("true", [])


def test_verify_plan_needs_the_direct_evaluation_to_agree(corridor):
    """A DFA that accepts what the formula rejects (here: its formula text swapped) cannot certify a plan."""
    import dataclasses

    from simba_cli.belief import initial_belief
    from simba_cli.check import verify_plan
    from simba_cli.logic import problem_dfa
    from simba_cli.planning import plan

    problem = corridor
    result = plan(problem, problem.formula(), seed=1, max_iterations=20)
    dfa, _ = problem_dfa(problem, problem.formula())
    b0 = initial_belief(problem)
    assert verify_plan(problem, dfa, result.nominal_controls, b0).accepting
    broken = dataclasses.replace(dfa, formula="G !wall & F goal & F beacon & G !beacon")
    check = verify_plan(problem, broken, result.nominal_controls, b0)
    assert not check.accepting and "direct LTLf evaluation" in check.reason
