"""The independent re-check of a plan (Theorem 1): re-propagate, relabel, run the DFA, demand acceptance.

`simba plan` runs it before it returns a plan and `simba check` runs it on a stored one. It imports nothing
of the search (only the problem, belief and logic layers): the belief is propagated afresh from
the problem's initial belief and the plan's per-step controls, every label is recomputed, and the DFA is
run with its own `step` on the atom sets; acceptance must be confirmed by the direct LTLf evaluation of the
label trace (logic.evaluate, no automaton), so a translation or pruning bug cannot certify a plan alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TypedDict

import numpy as np

from simba_cli.belief import Belief, belief_model, bounds, holds, label_risk, propagate, symbols
from simba_cli.belief import initial_belief as problem_initial_belief
from simba_cli.errors import PlanningError
from simba_cli.logic import problem_dfa
from simba_cli.logic.evaluate import satisfies
from simba_cli.problem.compiled import Atom, Problem

CONTROL_TOLERANCE = 1e-9


@dataclass(eq=False)
class Verification:
    """Outcome of `verify_plan`: `accepting` is True iff the plan satisfies the formula.

    Per step k = 0..N (the initial belief is step 0): nominal means, Sigma, Lambda, the risk after the step's
    measurement, DFA state after reading the label, the label itself, and the bounds (p_in, p_out) per
    proposition for the executed closed loop; `controls` (N x m) and `gates` (N,) the gated rule's gate at each
    step's measurement (k = 1..N); `noise_rule` the rule the beliefs follow."""

    accepting: bool
    reason: str
    failed_step: int | None
    controls: np.ndarray
    gates: np.ndarray
    means: np.ndarray
    Sigma: np.ndarray
    Lambda: np.ndarray
    risk: np.ndarray
    dfa_states: list[int]
    symbols: list[frozenset[Atom]]
    p_in: np.ndarray
    p_out: np.ndarray
    propositions: tuple[str, ...] = field(default=())
    noise_rule: str = "gated"
    blocking: tuple[Atom, ...] = ()


class _Trace(TypedDict):
    """The fields of a `Verification` that every outcome of `verify_plan` shares, whichever step failed."""

    controls: np.ndarray
    gates: np.ndarray
    means: np.ndarray
    Sigma: np.ndarray
    Lambda: np.ndarray
    risk: np.ndarray
    symbols: list[frozenset[Atom]]
    p_in: np.ndarray
    p_out: np.ndarray
    propositions: tuple[str, ...]
    noise_rule: str


def verify_plan(
    problem: Problem,
    dfa_or_formula,
    controls: np.ndarray,
    initial_belief: Belief | None = None,
    gates: np.ndarray | None = None,
) -> Verification:
    """Re-check a plan from scratch: propagate `initial_belief` (default: the problem's b0) under the per-step
    nominal `controls` (N x m) by the problem's noise rule at the plan's per-step `gates` (N,) (default the
    problem's gate), check control and state bounds, relabel every belief (less its risk), run the DFA on
    L(b_0) ... L(b_N) and evaluate the formula on that trace directly; accepting or not, with the first failing
    step and the reason. The gates only decide which R the model uses; every use is charged its own bound, so
    any gates give a sound check (docs/noise-rules.md)."""
    if isinstance(dfa_or_formula, str):
        formula = dfa_or_formula
        dfa = problem_dfa(problem, formula)[0]
    else:
        dfa = dfa_or_formula
        formula = dfa.formula
    model = belief_model(problem)
    system = problem.system
    U = np.asarray(controls, dtype=float).reshape(-1, model.m)
    b0 = problem_initial_belief(problem) if initial_belief is None else initial_belief
    G = np.full(len(U), model.noise.gate) if gates is None else np.asarray(gates, dtype=float).reshape(-1)
    if len(G) != len(U):
        raise PlanningError(f"a plan needs one gate per control: {len(U)} controls, {len(G)} gates")
    if len(U):
        path = propagate(model, b0, U, gates=G)
        means = np.concatenate([b0.mean[None], path.means])
        Sigma = np.concatenate([b0.Sigma[None], path.Sigma])
        Lambda = np.concatenate([b0.Lambda[None], path.Lambda])
        risk = np.concatenate([[b0.risk], path.risk])
    else:
        means, Sigma, Lambda, risk = b0.mean[None], b0.Sigma[None], b0.Lambda[None], np.array([b0.risk])
    before = label_risk(model, b0.risk, risk)
    p_in, p_out = bounds(model, means, Sigma + Lambda, before)
    labels = symbols(model, *holds(model, p_in, p_out))
    alphabet = frozenset(dfa.atoms)
    result: _Trace = dict(
        controls=U,
        gates=G,
        means=means,
        Sigma=Sigma,
        Lambda=Lambda,
        risk=risk,
        symbols=labels,
        p_in=p_in,
        p_out=p_out,
        propositions=model.propositions,
        noise_rule=model.noise.rule,
    )

    low, high = system.control_bounds[:, 0], system.control_bounds[:, 1]
    outside_u = np.flatnonzero(np.any((U < low - CONTROL_TOLERANCE) | (U > high + CONTROL_TOLERANCE), axis=1))
    state_low, state_high = system.state_bounds[:, 0], system.state_bounds[:, 1]
    outside_x = np.flatnonzero(np.any((means < state_low) | (means > state_high), axis=1))
    states: list[int] = []
    q = dfa.initial
    for k, symbol in enumerate(labels):
        if k and k - 1 in outside_u:
            j = int(np.argmax((U[k - 1] < low - CONTROL_TOLERANCE) | (U[k - 1] > high + CONTROL_TOLERANCE)))
            return Verification(
                False,
                f"the control of step {k - 1} leaves the control bounds: u[{j}] = "
                f"{U[k - 1, j]:.4g} is outside [{low[j]:g}, {high[j]:g}] by "
                f"{max(low[j] - U[k - 1, j], U[k - 1, j] - high[j]):.3g}",
                k - 1,
                dfa_states=states,
                **result,
            )
        if k in outside_x:
            j = int(np.argmax((means[k] < state_low) | (means[k] > state_high)))
            return Verification(
                False,
                f"the nominal state of step {k} leaves the state bounds: x[{j}] = "
                f"{means[k, j]:.4g} is outside [{state_low[j]:g}, {state_high[j]:g}] by "
                f"{max(state_low[j] - means[k, j], means[k, j] - state_high[j]):.3g}",
                k,
                dfa_states=states,
                **result,
            )
        bits = dfa.bits(symbol & alphabet)
        previous, q = q, dfa.step_bits(q, bits)
        shown = "{" + ", ".join(sorted(str(a) for a in symbol)) + "}"
        if q < 0:
            return Verification(
                False, f"step {k}: the label {shown} is not in the DFA's alphabet", k, dfa_states=states, **result
            )
        if q == dfa.sink:
            needed = _needed(dfa, previous, bits, lambda r: r >= 0 and r != dfa.sink)
            return Verification(
                False,
                f"step {k}: the label {shown} sends the DFA to its rejecting sink"
                + _explain(needed, model, p_in, p_out, before, [k]),
                k,
                dfa_states=states,
                blocking=needed,
                **result,
            )
        states.append(int(q))
    if q not in dfa.accepting:
        k = len(labels) - 1
        previous = states[-2] if len(states) > 1 else dfa.initial
        needed = _needed(dfa, previous, dfa.bits(labels[k] & alphabet), lambda r: r in dfa.accepting)
        steps = [k]
        if not needed:
            # No single literal at the last step would finish the task: name those every step onwards from the
            # state the run stayed in needs, with their best bound over the steps it stayed there.
            stay = len(states)
            while stay and states[stay - 1] == q:
                stay -= 1
            closer = dfa.dist_to_accepting
            needed = dfa.necessary_atoms(q, lambda r: r >= 0 and r != dfa.sink and closer[r] < closer[q])
            steps = list(range(stay, len(labels)))
        return Verification(
            False,
            f"the run ends in DFA state {q}, which is not accepting"
            + _explain(needed, model, p_in, p_out, before, steps),
            k,
            dfa_states=states,
            blocking=needed,
            **result,
        )
    if not satisfies(formula, labels):
        return Verification(
            False,
            "internal error: the DFA accepts the label trace but the direct LTLf evaluation of the formula rejects it",
            len(labels) - 1,
            dfa_states=states,
            **result,
        )
    return Verification(True, "accepting", None, dfa_states=states, **result)


def _needed(dfa, q: int, bits: int, good) -> tuple[Atom, ...]:
    """The atoms missing from letter `bits` each of which alone would have made the step from q good."""
    out = []
    for j, atom in enumerate(dfa.atoms):
        if not bits >> j & 1:
            nxt = int(dfa.table[q, bits | 1 << j])
            if good(nxt):
                out.append(atom)
    return tuple(out)


def shown_bound(value: float) -> str:
    """A probability bound to 4 decimals, floored: never rounded up to a threshold it misses (0.98996 is 0.9899)."""
    return f"{math.floor(float(value) * 1e4) / 1e4:.4f}"


def _explain(
    needed: tuple[Atom, ...], model, p_in: np.ndarray, p_out: np.ndarray, before: np.ndarray | None, steps: list[int]
) -> str:
    """'; it needed !o (P(outside o) >= 0.95, bound 0.912)' for the blocking literals of a failed step, or with
    several `steps` the best bound among them and its step; where the gated rule's risk was subtracted from
    that bound, the risk too (it is often what broke the literal)."""
    if not needed:
        return ""
    index = {name: i for i, name in enumerate(model.propositions)}
    parts = []
    for atom in needed:
        i = index[atom.name]
        values = (p_in if atom.inside else p_out)[steps, i]
        best = int(np.argmax(values))
        k = steps[best]
        where = "inside" if atom.inside else "outside"
        at = f" at step {k}, its best from step {steps[0]} on" if len(steps) > 1 else ""
        risk = "" if before is None or before[k] <= 0.0 else f", after subtracting the risk {before[k]:.3g} so far"
        parts.append(
            f"{atom} (P({where} {atom.name}) >= {model.thresholds[i]:g}, bound {shown_bound(values[best])}{at}{risk})"
        )
    return "; it needed " + " or ".join(parts)
