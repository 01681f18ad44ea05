"""A brute-force LTLf evaluator written from the definition (De Giacomo and Vardi 2013), the tests' oracle.

It evaluates a formula at every position of every trace of a batch at once: traces is an (T, n) integer
array of symbols, `literal(name, positive)` gives the (T, n) truth of a proposition (classical) or of a belief
atom. Quantifiers over positions are spelled out as loops over j >= i, exactly as in the definition.
"""

from __future__ import annotations

import itertools

import numpy as np

from simba_cli.logic.formula import Formula


def evaluate(f: Formula, n: int, literal, classical: bool) -> np.ndarray:
    """(T, n) truth of f at each position i of traces of length n; classical=False expects NNF."""
    op = f.op
    if op == "true":
        return np.ones_like(literal(None, True), dtype=bool)
    if op == "false":
        return np.zeros_like(literal(None, True), dtype=bool)
    if op == "ap":
        return literal(f.name, True)
    if op == "not":
        if not classical:
            assert f.args[0].op == "ap", "belief semantics is defined on the NNF"
            return literal(f.args[0].name, False)
        return ~evaluate(f.args[0], n, literal, classical)
    sub = [evaluate(arg, n, literal, classical) for arg in f.args]
    if op == "and":
        return sub[0] & sub[1]
    if op == "or":
        return sub[0] | sub[1]
    if op == "xor":
        return sub[0] ^ sub[1]
    if op == "implies":
        return ~sub[0] | sub[1]
    if op == "equiv":
        return sub[0] == sub[1]
    out = np.zeros_like(sub[0])
    for i in range(n):
        out[:, i] = _at(op, sub, i, n)
    return out


def _at(op: str, sub: list[np.ndarray], i: int, n: int) -> np.ndarray:
    if op == "X":  # strong: a next position exists and f holds there
        return sub[0][:, i + 1] if i + 1 < n else np.zeros(len(sub[0]), dtype=bool)
    if op == "N":  # weak: i is the last position or f holds at the next one
        return sub[0][:, i + 1] if i + 1 < n else np.ones(len(sub[0]), dtype=bool)
    if op == "F":
        return sub[0][:, i:].any(axis=1)
    if op == "G":
        return sub[0][:, i:].all(axis=1)
    f, g = sub
    if op == "U":  # exists j >= i: g at j and f at every k in [i, j)
        return np.any([g[:, j] & f[:, i:j].all(axis=1) for j in range(i, n)], axis=0)
    if op == "R":  # for all j >= i: g at j or f at some k in [i, j)
        return np.all([g[:, j] | f[:, i:j].any(axis=1) for j in range(i, n)], axis=0)
    if op == "W":  # f U g, or f at every j >= i
        until = np.any([g[:, j] & f[:, i:j].all(axis=1) for j in range(i, n)], axis=0)
        return until | f[:, i:].all(axis=1)
    if op == "M":  # exists j >= i: f at j and g at every k in [i, j]
        return np.any([f[:, j] & g[:, i : j + 1].all(axis=1) for j in range(i, n)], axis=0)
    raise ValueError(f"unknown operator {op}")


def all_traces(symbols: list[int], n: int) -> np.ndarray:
    """Every trace of length n over the given symbols, as a (len(symbols)**n, n) array."""
    return np.array(list(itertools.product(symbols, repeat=n)), dtype=np.int64).reshape(-1, n)


def satisfies(f: Formula, traces: np.ndarray, bit_of, classical: bool) -> np.ndarray:
    """(T,) truth of f at position 0; bit_of(name, positive) -> the symbol bit meaning that literal holds
    (classical: bit_of(name, True) only, a proposition being false when its bit is clear)."""
    n = traces.shape[1]

    def literal(name, positive):
        if name is None:
            return np.zeros(traces.shape, dtype=bool)
        return (traces & bit_of(name, positive)) != 0

    return evaluate(f, n, literal, classical)[:, 0]
