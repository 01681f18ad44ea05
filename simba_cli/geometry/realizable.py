"""Realizable symbols (paper section III.B.1): which sets of belief atoms some belief can satisfy at once.

A symbol with inside atoms S and outside atoms T is dropped only when (intersection of S's regions) minus
(union of T's regions) has empty interior AND the union bound makes that impossible: a belief satisfying every
atom puts mass at least 1 - sum(1 - p) on that set, which a non-degenerate Gaussian cannot do when the set has
no interior and the bound is positive. Supersets of dropped symbols are dropped; everything else is kept.
Regions are not clipped to the workspace (a belief's mass may lie outside it), so the test is conservative.
An inside atom is dropped altogether when its region is too small for any belief (`unholdable_atoms`).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable

import numpy as np
from scipy.special import ndtri

from simba_cli.geometry.polytopes import difference_has_interior, inradius, polygon
from simba_cli.geometry.polytopes import sufficient_spread as piece_sufficient_spread
from simba_cli.problem.compiled import Atom, Problem, Region
from simba_cli.system import covariance_floor, noise_floor

FLOOR_MARGIN = 1e-6
"""An atom is called unholdable only when the tightest possible spread exceeds its limit by this fraction, so
that rounding in the floor's computation cannot drop an atom a belief could hold."""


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
        return True  # the complement of bounded regions is never thin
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


def spread_limit(region: Region, threshold: float) -> tuple[float, float]:
    """(r, r / Phi^-1(p)): the largest inscribed radius r of the region's pieces, and the position std a belief
    may have at most in its narrowest direction for its inside bound to reach p. In a piece, the mean is within
    r of some face, whose violation probability is then at least Phi(-r / sigma_min), so the bound 1 - sum_j v_j
    is at most Phi(r / sigma_min) (a mean outside the piece gives less than 1/2)."""
    r = max(inradius(piece) for piece in region.pieces)
    return r, r / float(ndtri(threshold))


def sufficient_spread(region: Region, threshold: float) -> float:
    """The largest isotropic position std at which some piece's inside bound reaches `threshold` from its centre
    (`polytopes.sufficient_spread`): enough for the literal, where `spread_limit` gives what is needed."""
    return max(piece_sufficient_spread(piece, threshold) for piece in region.pieces)


def tightest_spread(problem: Problem) -> float:
    """A lower bound on the position std, in its narrowest direction, of every belief the model can reach: the
    start's own, and after each step the square root of the least eigenvalue of the position block of the
    state's covariance floor (`system.covariance_floor`) with the smallest R of the noise map
    (`system.noise_floor`)."""
    system, pos = problem.system, np.asarray(problem.system.position)
    start = np.asarray(problem.initial.covariance, dtype=float) + np.asarray(
        problem.initial.estimate_covariance, dtype=float
    )
    least = np.linalg.eigvalsh(start[np.ix_(pos, pos)])[0]
    R_floor = noise_floor([problem.noise.default] + [R for _, R in problem.noise.entries])
    for Y in covariance_floor(system.A, system.Q, system.C, R_floor, problem.initial.covariance):
        least = min(least, np.linalg.eigvalsh(Y[np.ix_(pos, pos)])[0])
    return float(np.sqrt(max(least, 0.0)))


def unusable_noise_regions(problem: Problem) -> list[str]:
    """Notes for listed noise regions that measure better than the default but that the gated rule can never
    use: a candidate R is used only where the state is inside its region with probability 1 - gate, which needs
    a position std of at most r / Phi^-1(1 - gate) (`spread_limit`), and no belief is that tight
    (`tightest_spread`)."""
    if problem.noise.rule != "gated" or not problem.noise.entries:
        return []
    tightest = tightest_spread(problem)
    notes = []
    for (name, _), better in zip(problem.noise.entries, problem.noise.better, strict=True):
        if not better:
            continue
        r, limit = spread_limit(problem.regions[name], 1.0 - problem.noise.gate)
        if tightest > limit:
            notes.append(
                f"measurement_noise: the gated rule never uses {name}'s R: a belief must be inside it with "
                f"probability 1 - gate = {1.0 - problem.noise.gate:g}, which needs a position std of at "
                f"most {limit:.3g} (its inscribed radius {r:.3g}), and no belief gets below {tightest:.3g}"
            )
    return notes


def unholdable_atoms(problem: Problem, atoms: Iterable[Atom]) -> dict[Atom, str]:
    """The inside atoms among `atoms` that no belief can hold, each with why: its region needs a narrower
    position spread (`spread_limit`) than any belief has (`tightest_spread`)."""
    inside = [a for a in atoms if a.inside]
    if not inside:
        return {}
    tightest = tightest_spread(problem)
    out = {}
    for atom in inside:
        prop = problem.propositions[atom.name]
        r, limit = spread_limit(problem.regions[prop.region], prop.probability)
        if tightest > limit * (1.0 + FLOOR_MARGIN):
            out[atom] = (
                f"{atom.name} needs a position std of at most {limit:.3g} in some direction (its region's "
                f"largest inscribed radius {r:.3g} over {float(ndtri(prop.probability)):.3g}, the normal "
                f"quantile of {prop.probability:g}), and no belief gets below {tightest:.3g} (the start's "
                "spread, or the filter's with the smallest R of the noise map at every step)"
            )
    return out


def realizable_symbols(problem: Problem, atoms: Iterable[Atom]) -> frozenset[frozenset[Atom]]:
    """Every symbol over `atoms` that a belief may satisfy (never both `a` and `!a`: each p > 0.5, and no
    `unholdable_atoms`).

    Built level by level from the empty symbol, extending only realizable symbols (the set is closed under
    removing atoms)."""
    never = unholdable_atoms(problem, atoms)
    atoms = tuple(a for a in atoms if a not in never)
    slack = {a: 1.0 - problem.propositions[a.name].probability for a in atoms}
    kept: set[frozenset[Atom]] = {frozenset()}
    level: list[frozenset[Atom]] = [frozenset()]
    while level:
        nxt: set[frozenset[Atom]] = set()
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
