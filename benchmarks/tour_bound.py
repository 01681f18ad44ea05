"""Straight-line lower bound on a tour's length and duration, to judge how far a plan's path is from the best.

The robot starts at the initial belief's mean position and must visit the region of every proposition the
formula names after an `F`; each leg is the Euclidean distance between consecutive regions (the first from
the start point), obstacles and uncertainty are ignored, and every visiting order is tried. Any path that
visits the regions in some order is at least that long, so the minimum is a lower bound.

Formulas handled: a conjunction whose conjuncts are `G ...` (ignored), `F x` and chains
`F (x & F (y & ...))` (x before y); anything else is an error. Regions: 2D `box`, `vertices`, `halfspaces`
and `union` of those, read from the YAML as docs/problem-format.md describes.

Duration: the velocity coordinates are the non-position states j that move a position, A[i][j] != 0 for a
position index i (read as m/s). Their `state_bounds` bound the speed by the norm of the per-axis limits
(per-axis bounds let a robot move sqrt(2) faster diagonally), so length / speed is a lower bound in seconds,
and in steps of `system.dt` (`steps`). `axis_steps` drives the length at the per-axis limit itself (a tour
"driven at its speed limit" of 2 m/s when the bounds say 2 m/s per axis), the yardstick a user quotes.
Without such states (a single integrator) or with one unbounded: no duration.

    .venv/bin/python benchmarks/tour_bound.py PROBLEM FORMULA
"""

from __future__ import annotations

import itertools
import math
import sys

import numpy as np
import yaml
from shapely.geometry import MultiPoint, Point, Polygon, box
from shapely.ops import unary_union


def matrix(spec) -> np.ndarray:
    """A matrix written as a nested list, `{identity: n}`, `{diag: [...]}` or `{scaled_identity: [n, s]}`."""
    if isinstance(spec, dict):
        if "identity" in spec:
            return np.eye(int(spec["identity"]))
        if "diag" in spec:
            return np.diag([float(v) for v in spec["diag"]])
        if "scaled_identity" in spec:
            n, s = spec["scaled_identity"]
            return float(s) * np.eye(int(n))
        raise ValueError(f"unknown matrix form {sorted(spec)}")
    return np.array([[float(v) for v in row] for row in spec], dtype=float)


def halfspace_polygon(A: np.ndarray, b: np.ndarray) -> Polygon:
    """The bounded 2D polygon A x <= b: the convex hull of the feasible pairwise intersections of its lines."""
    corners = []
    for i, j in itertools.combinations(range(len(b)), 2):
        M = A[[i, j]]
        if abs(np.linalg.det(M)) < 1e-12:
            continue
        x = np.linalg.solve(M, b[[i, j]])
        if np.all(A @ x <= b + 1e-9 * (1 + np.abs(b))):
            corners.append(tuple(x))
    hull = MultiPoint(corners).convex_hull
    if not isinstance(hull, Polygon) or hull.area <= 0:
        raise ValueError("halfspaces piece is empty, flat or unbounded")
    return hull


def shape(spec: dict):
    """One region shape of the problem file as a shapely geometry (2D only)."""
    if "box" in spec:
        (x0, x1), (y0, y1) = [[float(v) for v in pair] for pair in spec["box"]]
        return box(x0, y0, x1, y1)
    if "vertices" in spec:
        return Polygon([(float(x), float(y)) for x, y in spec["vertices"]])
    if "halfspaces" in spec:
        hs = spec["halfspaces"]
        return halfspace_polygon(matrix(hs["A"]), np.array([float(v) for v in np.ravel(hs["b"])]))
    if "union" in spec:
        return unary_union([shape(piece) for piece in spec["union"]])
    raise ValueError(f"unsupported region shape {sorted(spec)} (box, vertices, halfspaces, union)")


def split_top(text: str, sep: str = "&") -> list[str]:
    """Split a formula at the separators outside parentheses (`&&` counts as `&`)."""
    parts, depth, current = [], 0, ""
    for ch in text.replace("&&", "&"):
        depth += (ch == "(") - (ch == ")")
        if ch == sep and depth == 0:
            parts.append(current.strip())
            current = ""
        else:
            current += ch
    return parts + [current.strip()]


def strip_parens(text: str) -> str:
    """Drop parentheses that enclose the whole text."""
    text = text.strip()
    while text.startswith("(") and text.endswith(")"):
        depths = list(itertools.accumulate((ch == "(") - (ch == ")") for ch in text))
        if 0 in depths[:-1]:  # the first parenthesis closes before the end: "(a) & (b)"
            break
        text = text[1:-1].strip()
    return text


def chain(conjunct: str) -> list[str]:
    """The propositions of `F x` or `F (x & F (y & ...))`, in the order they must be visited."""
    body = strip_parens(conjunct)
    if not body.startswith("F"):
        raise ValueError(f"unsupported conjunct {conjunct!r} (only G ..., F x, F (x & F ...))")
    parts = split_top(strip_parens(body[1:]))
    name = parts[0]
    if not name.isidentifier() or len(parts) > 2:
        raise ValueError(f"unsupported conjunct {conjunct!r} (only G ..., F x, F (x & F ...))")
    return [name] + (chain(parts[1]) if len(parts) == 2 else [])


def chains(formula: str) -> list[list[str]]:
    """Every visiting chain of a conjunction of `G ...`, `F x` and `F (x & F ...)` conjuncts."""
    return [chain(c) for c in split_top(strip_parens(formula)) if not strip_parens(c).startswith("G")]


def axis_limits(system: dict) -> list[float] | None:
    """The speed limit of each state that moves a position; None when one is unbounded or there is none."""
    A, position = matrix(system["A"]), [int(i) for i in system["position"]]
    velocity = [j for j in range(len(A)) if j not in position and any(A[i, j] != 0 for i in position)]
    bounds = system.get("state_bounds") or [None] * len(A)
    limits = []
    for j in velocity:
        if bounds[j] is None:
            return None
        limits.append(max(abs(float(v)) for v in bounds[j]))
    return limits if velocity and all(math.isfinite(v) for v in limits) else None


def tour_lower_bound(path: str, formula_name: str) -> dict:
    """Best visiting order, its straight-line length (m), and the duration it needs at the speed limit."""
    with open(path, encoding="utf-8") as f:
        problem = yaml.safe_load(f)
    if len(problem["workspace"]["bounds"]) != 2:
        raise ValueError("only 2D workspaces are supported")
    system = problem["system"]
    if formula_name not in problem.get("formulas", {}):
        raise ValueError(f"no formula {formula_name!r}; the file has {', '.join(problem.get('formulas', {}))}")
    formula = problem["formulas"][formula_name]
    position = [int(i) for i in system["position"]]
    start = Point([float(problem["initial_belief"]["mean"][i]) for i in position])
    props = problem["propositions"]
    visit_chains = chains(formula)
    region = {n: shape(problem["regions"][props[n]["region"]]) for c in visit_chains for n in c}
    visits = [(c, k) for c, ch in enumerate(visit_chains) for k in range(len(ch))]

    best_length, best_order = math.inf, []
    for order in itertools.permutations(visits):
        if any(order.index((c, k)) > order.index((c, k + 1)) for c, k in visits if k + 1 < len(visit_chains[c])):
            continue
        names = [visit_chains[c][k] for c, k in order]
        length = start.distance(region[names[0]]) if names else 0.0
        length += sum(region[a].distance(region[b]) for a, b in itertools.pairwise(names))
        if length < best_length:
            best_length, best_order = length, names

    dt, limits = float(system["dt"]), axis_limits(system)
    speed = math.hypot(*limits) if limits else None
    duration = best_length / speed if speed else None
    return {
        "formula": formula,
        "order": best_order,
        "length_m": best_length,
        "axis_speed_mps": max(limits) if limits else None,
        "speed_mps": speed,
        "duration_s": duration,
        "steps": math.ceil(duration / dt - 1e-9) if duration is not None else None,
        "axis_steps": math.ceil(best_length / max(limits) / dt - 1e-9) if limits else None,
        "dt": dt,
    }


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[-1].strip(), file=sys.stderr)
        return 2
    try:
        r = tour_lower_bound(argv[0], argv[1])
    except KeyError as e:
        print(f"error: {argv[0]}: missing key {e}", file=sys.stderr)
        return 2
    except (OSError, ValueError, yaml.YAMLError) as e:
        print(f"error: {argv[0]}: {e}", file=sys.stderr)
        return 2
    print(f"{argv[1]}: {r['formula']}")
    print(f"best order: start -> {' -> '.join(r['order'])}")
    print(f"lower bound: {r['length_m']:.1f} m")
    if r["duration_s"] is None:
        print("duration: no finite speed limit on the velocity coordinates")
    else:
        print(
            f"speed at most {r['speed_mps']:.2f} m/s ({r['axis_speed_mps']:g} m/s per axis): "
            f"{r['duration_s']:.1f} s, {r['steps']} steps of {r['dt']:g} s"
        )
        print(
            f"at the speed limit {r['axis_speed_mps']:g} m/s: {r['length_m'] / r['axis_speed_mps']:.1f} s, "
            f"{r['axis_steps']} steps"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
