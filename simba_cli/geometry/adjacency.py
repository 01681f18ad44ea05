"""Region adjacency and the one-step reach of the nominal mean, for pruning DFA edges (paper section III.B.1).

A belief satisfying `a` (p > 0.5) has its mean in the convex hull of region a: outside it a separating
half-plane would hold at least half of the mass. So a symbol confines the mean to the intersection of the
hulls of its inside atoms (outside atoms confine nothing), and two consecutive symbols need mean sets no
farther apart than one step of the nominal dynamics can move.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence

import networkx as nx
import numpy as np
import shapely

from simba_cli.geometry.polytopes import hull, linf_distance, polygon
from simba_cli.problem.compiled import Atom, Problem, System

FREE = "free"


def step_bound(system: System) -> float | None:
    """An upper bound on how far the nominal position moves in one step, the norm of `System.position_reach`;
    None when a bound it needs is infinite."""
    reach = system.position_reach
    return float(np.linalg.norm(reach)) if np.isfinite(reach).all() else None


def start_reach(system: System, start: np.ndarray) -> float | None:
    """An upper bound on how far the nominal position moves in the first step from the start state `start` (n,):
    the norm over the position axes of |((A - I) x0)_i| + sum_j |B_ij| max|u_j| (the start's own velocity, not the
    state bounds'); None when a control that moves the position is unbounded."""
    pos = list(system.position)
    reach_u = np.abs(system.control_bounds).max(axis=1)
    B = np.abs(system.B[pos])
    if not np.isfinite(reach_u[(B > 0).any(axis=0)]).all():
        return None
    drift = np.abs(((system.A - np.eye(system.n)) @ np.asarray(start, dtype=float))[pos])
    return float(np.linalg.norm(drift + B[:, np.isfinite(reach_u)] @ reach_u[np.isfinite(reach_u)]))


def region_adjacency(problem: Problem, reach: float = 0.0) -> nx.Graph:
    """Regions and the free remainder of the workspace as nodes; an edge (attribute `distance`) between two
    that touch, intersect or lie within `reach`. In 3D distances are L-infinity (a lower bound) and the
    remainder is joined to every region."""
    g = nx.Graph()
    names = list(problem.regions)
    g.add_nodes_from(names + [FREE])
    if problem.dim == 2:
        shapes = {name: polygon(region) for name, region in problem.regions.items()}
        lo, hi = problem.workspace[:, 0], problem.workspace[:, 1]
        shapes[FREE] = shapely.box(lo[0], lo[1], hi[0], hi[1]).difference(shapely.union_all(list(shapes.values())))
        for u, v in itertools.combinations(names + [FREE], 2):
            if shapes[u].is_empty or shapes[v].is_empty:
                continue
            dist = shapes[u].distance(shapes[v])
            if dist <= reach:
                g.add_edge(u, v, distance=dist)
        return g
    for u, v in itertools.combinations(names, 2):
        dist = min(
            linf_distance((p.A, p.b), (q.A, q.b)) for p in problem.regions[u].pieces for q in problem.regions[v].pieces
        )
        if dist <= reach:
            g.add_edge(u, v, distance=dist)
    for u in names:
        g.add_edge(u, FREE, distance=0.0)
    return g


def _inside_regions(problem: Problem, symbol: Iterable[Atom]) -> tuple[str, ...]:
    return tuple(sorted({problem.propositions[a.name].region for a in symbol if a.inside}))


def mean_set(problem: Problem, symbol: Iterable[Atom]):
    """Where the nominal mean of a belief with this label can be: the intersection of the hulls of its inside
    atoms' regions (shapely in 2D, (A, b) otherwise); None when unconstrained."""
    regions = _inside_regions(problem, symbol)
    if not regions:
        return None
    if problem.dim == 2:
        core = polygon(problem.regions[regions[0]]).convex_hull
        for name in regions[1:]:
            core = core.intersection(polygon(problem.regions[name]).convex_hull)
        return core
    parts = [hull(problem.regions[name]) for name in regions]
    return np.vstack([A for A, _ in parts]), np.concatenate([b for _, b in parts])


def symbol_distances(problem: Problem, symbols: Sequence[Iterable[Atom]]) -> np.ndarray:
    """(k, k) lower bounds on the distance between the mean sets of the symbols (0 when one is unconstrained;
    inf when a mean set is empty). Computed once per pair of distinct inside-region sets."""
    keys, sets = _mean_sets(problem, symbols)
    distinct = sorted(sets)
    between = {}
    for u, v in itertools.combinations(distinct, 2):
        between[u, v] = between[v, u] = _set_distance(problem, sets[u], sets[v])
    k = len(keys)
    out = np.zeros((k, k))
    for i, j in itertools.combinations(range(k), 2):
        if keys[i] != keys[j]:
            out[i, j] = out[j, i] = between[keys[i], keys[j]]
    return out


def point_distances(problem: Problem, point: np.ndarray, symbols: Sequence[Iterable[Atom]]) -> np.ndarray:
    """(k,) lower bounds on the distance from the position `point` (d,) to each symbol's mean set (0 when it is
    unconstrained, inf when it is empty), as `symbol_distances` measures between mean sets."""
    point = np.asarray(point, dtype=float)
    eye = np.eye(len(point))
    spot = shapely.Point(*point) if problem.dim == 2 else (np.vstack([eye, -eye]), np.r_[point, -point])
    keys, sets = _mean_sets(problem, symbols)
    between = {key: _set_distance(problem, core, spot) for key, core in sets.items()}
    return np.array([between[key] for key in keys])


def _mean_sets(problem: Problem, symbols: Sequence[Iterable[Atom]]) -> tuple[list[tuple[str, ...]], dict]:
    """Each symbol's inside-region set (its key) and the mean set of every distinct key (`mean_set`)."""
    keys = [_inside_regions(problem, s) for s in symbols]
    return keys, {key: mean_set(problem, [Atom(name, True) for name in _props_of(problem, key)]) for key in set(keys)}


def _set_distance(problem: Problem, a, b) -> float:
    """A lower bound on the distance between two mean sets: 0 when either is unconstrained (None), inf when
    either is empty; shapely's in 2D, L-infinity by LP otherwise."""
    if a is None or b is None:
        return 0.0
    if problem.dim == 2:
        return np.inf if a.is_empty or b.is_empty else float(a.distance(b))
    return linf_distance(a, b)


def _props_of(problem: Problem, regions: tuple[str, ...]) -> list[str]:
    """One proposition per region name (the mean set depends only on the regions)."""
    by_region: dict[str, str] = {}
    for name, prop in problem.propositions.items():
        by_region.setdefault(prop.region, name)
    return [by_region[r] for r in regions]
