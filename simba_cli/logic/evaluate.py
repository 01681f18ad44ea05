"""Direct LTLf evaluation of a finite trace of belief symbols, from the semantics (De Giacomo and Vardi 2013).

No automaton is involved: the plan check runs this beside the DFA, so that a bug in the translation or the
pruning cannot certify a plan on its own. One backward pass over the trace per subformula, O(N |f|).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from simba_cli.logic.formula import Formula, parse, to_nnf
from simba_cli.problem.compiled import Atom


def satisfies(formula: Formula | str, trace: Sequence[frozenset[Atom]]) -> bool:
    """Whether the non-empty finite trace satisfies the formula at position 0 (belief semantics: the NNF
    literal `!a` is the atom Atom(a, inside=False), not the absence of `a`)."""
    if not trace:
        raise ValueError("LTLf traces are non-empty")
    f = to_nnf(parse(formula) if isinstance(formula, str) else formula)
    return bool(_values(f, trace, {})[0])


def _values(f: Formula, trace: Sequence[frozenset[Atom]], memo: dict) -> np.ndarray:
    """Truth of `f` at every position of the trace (boolean array of length N)."""
    if f in memo:
        return memo[f]
    n = len(trace)
    op = f.op
    if op == "true":
        out = np.ones(n, dtype=bool)
    elif op == "false":
        out = np.zeros(n, dtype=bool)
    elif op == "ap":
        out = np.array([Atom(f.ap_name, True) in s for s in trace])
    elif op == "not":  # in NNF only in front of a proposition
        out = np.array([Atom(f.args[0].ap_name, False) in s for s in trace])
    elif op == "and":
        out = _values(f.args[0], trace, memo) & _values(f.args[1], trace, memo)
    elif op == "or":
        out = _values(f.args[0], trace, memo) | _values(f.args[1], trace, memo)
    elif op in ("X", "N"):
        sub = _values(f.args[0], trace, memo)
        last = op == "N"  # strong next is false at the last position, weak next true
        out = np.append(sub[1:], last)
    else:
        out = _backward(op, [_values(arg, trace, memo) for arg in f.args], n)
    memo[f] = out
    return out


def _backward(op: str, sub: list[np.ndarray], n: int) -> np.ndarray:
    """F, G, U, R, W, M by their one-step unfoldings, from the last position back to the first."""
    out = np.zeros(n, dtype=bool)
    later = None  # the value at i + 1; None at the last position
    for i in range(n - 1, -1, -1):
        if op == "F":
            value = sub[0][i] or bool(later)
        elif op == "G":
            value = sub[0][i] and (later is None or later)
        elif op == "U":  # f U g: g now, or f now and (f U g) next (strong: needs a next position)
            value = sub[1][i] or (sub[0][i] and bool(later))
        elif op == "W":  # f W g: as U, but f to the end also satisfies it
            value = sub[1][i] or (sub[0][i] and (later is None or later))
        elif op == "R":  # f R g: g now, and f now or (f R g) next (weak: the end releases)
            value = sub[1][i] and (sub[0][i] or later is None or later)
        elif op == "M":  # f M g: as R, but f must eventually hold
            value = sub[1][i] and (sub[0][i] or bool(later))
        else:
            raise ValueError(f"operator {op!r} is not in negation normal form")
        out[i] = value
        later = bool(value)
    return out
