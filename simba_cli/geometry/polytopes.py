"""Small exact-or-conservative operations on the convex pieces of regions: shapely in 2D, LPs in any dimension."""

from __future__ import annotations

import numpy as np
import shapely
from scipy.optimize import brentq, linprog
from scipy.spatial import ConvexHull
from scipy.special import ndtr

from simba_cli.problem.compiled import Polytope, Region

INTERIOR_TOL = 1e-9


def polygon(region: Region) -> shapely.Geometry:
    """The 2D region as a shapely geometry: the union of its convex pieces."""
    return shapely.union_all([shapely.MultiPoint(p.vertices).convex_hull for p in region.pieces])


def hull(region: Region) -> tuple[np.ndarray, np.ndarray]:
    """(A, b) of the convex hull of a region (of all its pieces' vertices), unit-normal rows."""
    if len(region.pieces) == 1:
        return region.pieces[0].A, region.pieces[0].b
    h = ConvexHull(np.vstack([p.vertices for p in region.pieces]))
    return h.equations[:, :-1], -h.equations[:, -1]


def _chebyshev_radius(A: np.ndarray, b: np.ndarray, cap: float | None) -> float:
    """The radius of the largest ball in {x : A x <= b} (at most `cap`; 0 if the set is empty), by the
    Chebyshev-centre LP."""
    d = A.shape[1]
    norms = np.linalg.norm(A, axis=1)
    res = linprog(
        np.r_[np.zeros(d), -1.0],
        A_ub=np.hstack([A, norms[:, None]]),
        b_ub=b,
        bounds=[(None, None)] * d + [(0, cap)],
        method="highs",
    )
    return float(-res.fun) if res.status == 0 else 0.0


def has_interior(A: np.ndarray, b: np.ndarray) -> bool:
    """Whether {x : A x <= b} contains a ball of radius > INTERIOR_TOL (Chebyshev-centre LP)."""
    return _chebyshev_radius(A, b, 1.0) > INTERIOR_TOL


def inradius(piece: Polytope) -> float:
    """The radius of the largest ball inside a convex piece: every point of the piece is at most this far
    from one of its faces."""
    return _chebyshev_radius(piece.A, piece.b, None)


def standardized_depth(piece: Polytope, scales: np.ndarray) -> float:
    """t* = max over x of min_j (b_j - a_j^T x) / s_j, the deepest a point gets into the piece with each face's
    distance measured in its own unit s_j >= 0 (`scales`, one per row), by the LP: maximize t subject to
    a_j^T x + s_j t <= b_j. A face with s_j = 0 only keeps x on its side. -inf for an empty piece; +inf when the
    LP is unbounded (every s_j = 0) and, to stay an upper bound, when the solver does not report an optimum.
    x is measured from the vertex centroid, so the LP sees distances of the piece's own size."""
    d = piece.dim
    centre = piece.vertices.mean(axis=0)
    res = linprog(
        np.r_[np.zeros(d), -1.0],
        A_ub=np.c_[piece.A, np.asarray(scales, dtype=float)],
        b_ub=piece.b - piece.A @ centre,
        bounds=[(None, None)] * (d + 1),
        method="highs",
    )
    if res.status == 2:
        return -np.inf
    return float(-res.fun) if res.status == 0 else np.inf


def box_growth(piece: Polytope, centre: np.ndarray, base: np.ndarray, rate: np.ndarray) -> float:
    """The least tau >= 0 at which the piece meets the box |x_i - centre_i| <= base_i + tau rate_i (axes with an
    infinite base or rate do not confine), by LP; inf when no tau does, 0 when the solver reports no optimum
    (so that the answer stays a lower bound)."""
    d = piece.dim
    base, rate = np.asarray(base, dtype=float), np.asarray(rate, dtype=float)
    axes = np.flatnonzero(np.isfinite(base) & np.isfinite(rate))
    if not len(axes):
        return 0.0
    eye = np.eye(d)[axes]
    res = linprog(
        np.r_[np.zeros(d), 1.0],
        A_ub=np.vstack([np.c_[piece.A, np.zeros(len(piece.A))], np.c_[eye, -rate[axes]], np.c_[-eye, -rate[axes]]]),
        b_ub=np.r_[piece.b, base[axes] + centre[axes], base[axes] - centre[axes]],
        bounds=[(None, None)] * d + [(0, None)],
        method="highs",
    )
    if res.status == 2:
        return np.inf
    return float(res.fun) if res.status == 0 else 0.0


def sufficient_spread(piece: Polytope, threshold: float) -> float:
    """The largest isotropic position std sigma at which the labels' inside bound 1 - sum_j Phi(-m_j / sigma)
    reaches `threshold` for a mean at the piece's vertex centroid or Chebyshev centre (m_j the distances to the
    faces): a spread that suffices, where `inradius` / Phi^-1(p) is one that is needed."""
    norms = np.linalg.norm(piece.A, axis=1)
    centres = [piece.vertices.mean(axis=0)]
    res = linprog(
        np.r_[np.zeros(piece.A.shape[1]), -1.0],
        A_ub=np.c_[piece.A, norms],
        b_ub=piece.b,
        bounds=[(None, None)] * piece.A.shape[1] + [(0, None)],
        method="highs",
    )
    if res.status == 0:
        centres.append(res.x[:-1])
    best = 0.0
    for centre in centres:
        margins = (piece.b - piece.A @ centre) / norms
        if margins.min() <= 0.0:
            continue

        def excess(sigma: float, m=margins) -> float:
            return float(ndtr(-m / sigma).sum()) - (1.0 - threshold)

        high = float(margins.max())
        while excess(high) < 0.0:
            high *= 2.0
        best = max(best, brentq(excess, margins.min() * 1e-9, high, xtol=1e-12 * high, rtol=1e-10))
    return best


def difference_has_interior(cell: tuple[np.ndarray, np.ndarray], holes: list[Polytope]) -> bool:
    """Whether cell minus the union of the convex `holes` has non-empty interior: outside a hole means beyond
    one of its facets, so search (depth first, pruned by LPs) for one facet per hole leaving a fat cell."""
    A, b = cell
    if not has_interior(A, b):
        return False
    if not holes:
        return True
    hole, rest = holes[0], holes[1:]
    if not has_interior(np.vstack([A, hole.A]), np.r_[b, hole.b]):
        return difference_has_interior(cell, rest)  # this hole does not cut the cell
    for a_j, b_j in zip(hole.A, hole.b, strict=True):
        if difference_has_interior((np.vstack([A, -a_j]), np.r_[b, -b_j]), rest):
            return True
    return False


def linf_distance(first: tuple[np.ndarray, np.ndarray], second: tuple[np.ndarray, np.ndarray]) -> float:
    """The L-infinity distance between two polytopes (a lower bound of the Euclidean one), by LP."""
    (A1, b1), (A2, b2) = first, second
    d = A1.shape[1]
    eye = np.eye(d)
    rows = [
        np.hstack([A1, np.zeros((len(A1), d)), np.zeros((len(A1), 1))]),
        np.hstack([np.zeros((len(A2), d)), A2, np.zeros((len(A2), 1))]),
        np.hstack([eye, -eye, -np.ones((d, 1))]),
        np.hstack([-eye, eye, -np.ones((d, 1))]),
    ]
    res = linprog(
        np.r_[np.zeros(2 * d), 1.0],
        A_ub=np.vstack(rows),
        b_ub=np.r_[b1, b2, np.zeros(2 * d)],
        bounds=[(None, None)] * (2 * d) + [(0, None)],
        method="highs",
    )
    if res.status != 0:
        return np.inf if res.status == 2 else 0.0
    return float(res.fun)
