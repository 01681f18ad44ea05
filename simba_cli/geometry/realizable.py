"""Realizable symbols (paper section III.B.1): which sets of belief atoms some belief can satisfy at once.

A symbol with inside atoms S and outside atoms T is dropped only when (intersection of S's regions) minus
(union of T's regions) has empty interior AND the union bound makes that impossible: a belief satisfying every
atom puts mass at least 1 - sum(1 - p) on that set, which a non-degenerate Gaussian cannot do when the set has
no interior and the bound is positive. Supersets of dropped symbols are dropped; everything else is kept.
Regions are not clipped to the workspace (a belief's mass may lie outside it), so the test is conservative.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable

import numpy as np

from simba_cli.geometry.polytopes import difference_has_interior, polygon
from simba_cli.problem.compiled import Atom, Problem, Region


def _regions(problem: Problem, symbol: Iterable[Atom], inside: bool) -> list[Region]:
    return [problem.regions[problem.propositions[a.name].region] for a in symbol if a.inside == inside]


def symbol_has_interior(problem: Problem, symbol: Iterable[Atom]) -> bool:
    """Whether the set where every atom of the symbol holds for a point has non-empty interior (shapely in
    2D, linear programs otherwise)."""
    symbol = tuple(symbol)
    if problem.dim != 2:
        return symbol_has_interior_lp(problem, symbol)
    inside, outside = _regions(problem, symbol, True), _regions(problem, symbol, False)
    if not inside:
        return True   # the complement of bounded regions is never thin
    core = polygon(inside[0])
    for region in inside[1:]:
        core = core.intersection(polygon(region))
    for region in outside:
        core = core.difference(polygon(region))
    return core.area > 0


def symbol_has_interior_lp(problem: Problem, symbol: Iterable[Atom]) -> bool:
    """The same test in any dimension: one convex piece per inside region, one violated facet per hole."""
    symbol = tuple(symbol)
    inside, outside = _regions(problem, symbol, True), _regions(problem, symbol, False)
    if not inside:
        return True
    holes = [piece for region in outside for piece in region.pieces]
    for pieces in itertools.product(*(region.pieces for region in inside)):
        cell = (np.vstack([p.A for p in pieces]), np.concatenate([p.b for p in pieces]))
        if difference_has_interior(cell, holes):
            return True
    return False


def realizable_symbols(problem: Problem, atoms: Iterable[Atom]) -> frozenset[frozenset[Atom]]:
    """Every symbol over `atoms` that a belief may satisfy (never both `a` and `!a`: each p > 0.5).

    Built level by level from the empty symbol, extending only realizable symbols (the set is closed under
    removing atoms)."""
    atoms = tuple(atoms)
    slack = {a: 1.0 - problem.propositions[a.name].probability for a in atoms}
    kept: set[frozenset[Atom]] = {frozenset()}
    level = [frozenset()]
    while level:
        nxt = set()
        for symbol in level:
            for atom in atoms:
                if atom in symbol or Atom(atom.name, not atom.inside) in symbol:
                    continue
                bigger = symbol | {atom}
                if bigger in kept or bigger in nxt:
                    continue
                if not all(bigger - {x} in kept for x in bigger):
                    continue
                if sum(slack[x] for x in bigger) >= 1.0 or symbol_has_interior(problem, bigger):
                    nxt.add(bigger)
        kept |= nxt
        level = list(nxt)
    return frozenset(kept)
