"""Region shapes of a problem file compiled to convex pieces {x : A x <= b} with their vertices.

Checks that a piece is convex, non-degenerate, of the workspace's dimension and inside the workspace.
"""

from __future__ import annotations

import itertools

import numpy as np
import shapely
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

from simba_cli.problem.compiled import Polytope
from simba_cli.problem.model import ShapeSpec

_TOL = 1e-9


class ShapeError(ValueError):
    """A shape is malformed; the loader adds the file and field."""

    def __init__(self, message: str, where: str = ""):
        self.where = where
        super().__init__(message)


def compile_shape(shape: ShapeSpec, workspace: np.ndarray, *, inside: bool = True) -> tuple[tuple[Polytope, ...], str]:
    """The convex pieces of `shape` and its kind ("box", "polytope" or "union"); with `inside`, every piece
    must lie in the workspace."""
    if shape.union is not None:
        pieces = []
        for i, piece in enumerate(shape.union):
            try:
                pieces.append(_compile_convex(piece, workspace, inside))
            except ShapeError as err:
                raise ShapeError(str(err), f"union[{i}]" + (f".{err.where}" if err.where else "")) from None
        return tuple(pieces), "union"
    return (_compile_convex(shape, workspace, inside),), "box" if shape.box is not None else "polytope"


def _compile_convex(shape: ShapeSpec, workspace: np.ndarray, inside: bool) -> Polytope:
    d = workspace.shape[0]
    if shape.box is not None:
        piece = box_polytope(_as_box(shape.box, d))
    elif shape.halfspaces is not None:
        piece = _from_halfspaces(shape.halfspaces.A, shape.halfspaces.b, d)
    else:
        assert shape.vertices is not None, "a convex shape has exactly one of box, halfspaces, vertices (validated)"
        piece = _from_vertices(shape.vertices, d)
    if inside:
        _check_inside(piece, workspace)
    return piece


def _as_box(bounds: list[tuple[float, float]], d: int) -> np.ndarray:
    box = np.asarray(bounds, dtype=float)
    if box.shape != (d, 2):
        raise ShapeError(f"expected {d} [low, high] pairs (the workspace has {d} dimensions), got {len(box)}", "box")
    for i, (lo, hi) in enumerate(box):
        if not lo < hi:
            raise ShapeError(f"dimension {i}: low {lo:g} must be below high {hi:g} (empty or degenerate box)", "box")
    return box


def box_polytope(box: np.ndarray) -> Polytope:
    """The box prod [lo_i, hi_i] as half-spaces (+e_i x <= hi_i, -e_i x <= -lo_i) and its 2^d corners."""
    d = box.shape[0]
    eye = np.eye(d)
    A = np.vstack([eye, -eye])
    b = np.concatenate([box[:, 1], -box[:, 0]])
    vertices = np.array(list(itertools.product(*box)), dtype=float)
    return Polytope(A=A, b=b, vertices=vertices)


def _finite(values: np.ndarray, where: str) -> None:
    bad = np.argwhere(~np.isfinite(values))
    if len(bad):
        index = "".join(f"[{int(i)}]" for i in bad[0])
        raise ShapeError(f"entries must be finite numbers, but entry {index} is {values[tuple(bad[0])]}", where)


def _from_halfspaces(A_rows: list[list[float]], b_vals: list[float], d: int) -> Polytope:
    A = np.asarray(A_rows, dtype=float)
    b = np.asarray(b_vals, dtype=float)
    if A.ndim != 2 or A.shape[1] != d:
        raise ShapeError(
            f"expected k x {d} (one row per half-space, {d} columns), got "
            f"{A.shape[0]}x{A.shape[1] if A.ndim == 2 else 0}",
            "halfspaces.A",
        )
    if b.shape != (A.shape[0],):
        raise ShapeError(f"expected {A.shape[0]} offsets (one per row of A), got {b.size}", "halfspaces.b")
    _finite(A, "halfspaces.A")
    _finite(b, "halfspaces.b")
    norms = np.linalg.norm(A, axis=1)
    if np.any(norms < _TOL):
        raise ShapeError(f"row {int(np.argmin(norms))} of A is zero", "halfspaces.A")
    A, b = A / norms[:, None], b / norms
    # Chebyshev centre: the largest ball inside; a radius of ~0 means empty or flat, unbounded means open.
    res = linprog(
        np.r_[np.zeros(d), -1.0],
        A_ub=np.c_[A, np.ones(len(A))],
        b_ub=b,
        bounds=[(None, None)] * d + [(0, None)],
        method="highs",
    )
    if res.status == 3:
        raise ShapeError("the half-spaces do not bound a finite region", "halfspaces")
    if res.status != 0 or res.x[-1] <= 1e-7:
        raise ShapeError("the half-spaces describe an empty or degenerate (flat) region", "halfspaces")
    open_side = _unbounded_direction(A, b)
    if open_side is not None:
        axis, sign = open_side
        raise ShapeError(
            f"the half-spaces do not bound a finite region: coordinate {axis} grows without bound "
            f"{'upwards' if sign > 0 else 'downwards'} (add a half-space that closes it)",
            "halfspaces",
        )
    try:
        hs = HalfspaceIntersection(np.c_[A, -b], res.x[:d])
    except QhullError as err:
        raise ShapeError(f"cannot intersect the half-spaces ({err.__class__.__name__})", "halfspaces") from None
    vertices = np.unique(np.round(hs.intersections, 12), axis=0)
    return Polytope(A=A, b=b, vertices=vertices)


def _unbounded_direction(A: np.ndarray, b: np.ndarray) -> tuple[int, int] | None:
    """A coordinate axis and sign along which the non-empty {x: A x <= b} is unbounded, or None if it is
    bounded. Bounded iff A has full column rank and some lambda >= 1 has A^T lambda = 0 (Gordan: then no
    y != 0 has A y <= 0); only an unbounded piece pays for the per-axis programs that name a direction."""
    m, d = A.shape
    if (
        np.linalg.matrix_rank(A) == d
        and linprog(np.zeros(m), A_eq=A.T, b_eq=np.zeros(d), bounds=[(1, None)] * m, method="highs").status == 0
    ):
        return None
    for axis in range(d):
        for sign in (1, -1):
            if linprog(-sign * np.eye(d)[axis], A_ub=A, b_ub=b, bounds=[(None, None)] * d, method="highs").status == 3:
                return axis, sign
    return None


def _from_vertices(points: list[list[float]], d: int) -> Polytope:
    widths = sorted({len(p) for p in points})
    if widths != [d]:
        odd = next(i for i, p in enumerate(points) if len(p) != d) if points else 0
        got = f"point {odd} has {len(points[odd])}" if points else "no points"
        raise ShapeError(f"expected points with {d} coordinates (the workspace's dimension), but {got}", "vertices")
    pts = np.asarray(points, dtype=float)
    _finite(pts, "vertices")
    if len(pts) < d + 1:
        raise ShapeError(f"needs at least {d + 1} points, got {len(pts)}", "vertices")
    try:
        hull = ConvexHull(pts)
    except QhullError:
        raise ShapeError(
            "the points are degenerate (collinear or coplanar): the piece has no interior", "vertices"
        ) from None
    if hull.volume <= _TOL:
        raise ShapeError("the points enclose no area or volume", "vertices")
    if d == 2:
        _check_convex_polygon(pts, hull)
    A, b = _dedupe_planes(hull.equations[:, :-1], -hull.equations[:, -1])
    return Polytope(A=A, b=b, vertices=pts[hull.vertices])


def _check_convex_polygon(pts: np.ndarray, hull: ConvexHull) -> None:
    """In 2D the list must be a convex polygon: every point a hull corner, in hull order (either way round)."""
    inner = sorted(set(range(len(pts))) - set(hull.vertices))
    if inner:
        raise ShapeError(
            f"the polygon is not convex: vertex {inner[0]} {pts[inner[0]].tolist()} lies inside "
            "or on an edge of the others' hull (split it into convex pieces with union)",
            "vertices",
        )
    order = list(hull.vertices)  # counter-clockwise in 2D
    start = order.index(0)
    ccw = order[start:] + order[:start]
    cw = [ccw[0]] + ccw[1:][::-1]
    if list(range(len(pts))) not in (ccw, cw):
        raise ShapeError("the vertices are not in order around the polygon (the edges cross)", "vertices")


def _dedupe_planes(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Qhull triangulates facets in 3D, repeating planes; keep one row per distinct plane."""
    keys = np.round(np.c_[A, b], 9)
    _, index = np.unique(keys, axis=0, return_index=True)
    index = np.sort(index)
    return A[index], b[index]


def _check_inside(piece: Polytope, workspace: np.ndarray) -> None:
    lo, hi = workspace[:, 0], workspace[:, 1]
    out = np.any((piece.vertices < lo - 1e-9) | (piece.vertices > hi + 1e-9), axis=1)
    if np.any(out):
        raise ShapeError(
            f"the piece extends outside the workspace (a corner at "
            f"{np.round(piece.vertices[np.argmax(out)], 6).tolist()}); only a region that no "
            "proposition uses, only the measurement-noise map, may"
        )


def measure(pieces: tuple[Polytope, ...]) -> float:
    """Area (2D, exact via shapely's union) or volume (3D: the pieces' sum, exact when they do not overlap)."""
    if pieces[0].dim == 2:
        polygons = [shapely.Polygon(p.vertices[ConvexHull(p.vertices).vertices]) for p in pieces]
        return float(shapely.unary_union(polygons).area)
    return float(sum(ConvexHull(p.vertices).volume for p in pieces))
