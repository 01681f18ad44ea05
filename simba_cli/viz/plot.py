"""Pictures of a problem and a plan: regions by role, the nominal path coloured by DFA state, the
belief's confidence ellipses, optional search trees and Monte Carlo paths. Headless: a bare matplotlib
Figure rendered by the Agg (or SVG/PDF) canvas into bytes, then written atomically.
"""

from __future__ import annotations

import io
import math
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Ellipse, Patch, Polygon, Rectangle
from matplotlib.patheffects import withStroke
from scipy.spatial import ConvexHull
from scipy.stats import chi2

from simba_cli.errors import FormulaError, SpecError
from simba_cli.io.files import atomic_write_bytes
from simba_cli.io.plan import StoredPlan
from simba_cli.logic import formula_roles
from simba_cli.problem.compiled import Problem

FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
VIEWS = ("auto", "top", "side")
AXIS_NAMES = ("x", "y", "z")
ROLE_STYLE: dict[str, dict[str, Any]] = {
    "obstacle": {"facecolor": "#4d4d4d", "edgecolor": "#1a1a1a", "alpha": 0.75, "label": "obstacle (always avoided)"},
    "target": {"facecolor": "#2ca02c", "edgecolor": "#1b6e1b", "alpha": 0.35, "label": "target"},
    "measurement": {"facecolor": "#9ecae1", "edgecolor": "#3182bd", "alpha": 0.35, "label": "good measurements"},
    "degraded": {
        "facecolor": "none",
        "edgecolor": "#b2182b",
        "alpha": 0.8,
        "hatch": "//",
        "label": "worse measurements",
    },
    "other": {"facecolor": "none", "edgecolor": "#777777", "alpha": 1.0, "label": "other region"},
}
ROLE_ORDER = ("measurement", "degraded", "other", "target", "obstacle")
LABEL_HALO = [withStroke(linewidth=2.5, foreground="white")]
STATE_COLORS = ("#1f77b4", "#ff7f0e", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22")


def region_roles(problem: Problem, formula_text: str | None) -> dict[str, str]:
    """The role that decides each region's fill: obstacle, else target, else good or worse measurements (a
    noise-map region whose R has a smaller or larger trace than the default), else other."""
    targets, obstacles = formula_roles(formula_text) if formula_text else (set(), set())
    default = np.trace(problem.noise.default)
    good = {name for name, R in problem.noise.entries if np.trace(R) < default}
    worse = {name for name, R in problem.noise.entries if np.trace(R) > default}
    roles = {}
    for name in problem.regions:
        props = {p.name for p in problem.propositions.values() if p.region == name}
        roles[name] = (
            "obstacle"
            if props & obstacles
            else "target"
            if props & targets
            else "measurement"
            if name in good
            else "degraded"
            if name in worse
            else "other"
        )
    return roles


def _hull(points: np.ndarray) -> np.ndarray:
    """The 2D convex hull of points in counter-clockwise order."""
    return points[ConvexHull(points).vertices]


def _ellipse(mean2: np.ndarray, cov2: np.ndarray, radius: float, **style) -> Ellipse:
    """The ellipse {x : (x - m)^T S^-1 (x - m) <= radius^2} of a 2D Gaussian marginal."""
    w, V = np.linalg.eigh(cov2)
    w = np.sqrt(np.maximum(w, 0.0))
    angle = np.degrees(np.arctan2(V[1, 1], V[0, 1]))
    return Ellipse(tuple(mean2), 2 * radius * w[1], 2 * radius * w[0], angle=angle, **style)


def _tree_positions(problem: Problem, means: np.ndarray) -> np.ndarray:
    return means if means.shape[1] == problem.dim else means[:, list(problem.system.position)]


def _views(problem: Problem, view: str) -> list[tuple[str, tuple[int, int]]]:
    if view not in VIEWS:
        raise SpecError(f"unknown view {view!r}: use one of {', '.join(VIEWS)}", field="view")
    if problem.dim == 2:
        if view == "side":
            raise SpecError("a 2D problem has only the top view", field="view")
        return [("top", (0, 1))]
    views = {"top": ("top view", (0, 1)), "side": ("side view", (0, 2))}
    return [views["top"], views["side"]] if view == "auto" else [views[view]]


def _draw_view(
    ax,
    problem: Problem,
    axes: tuple[int, int],
    roles: dict[str, str],
    plan: StoredPlan | None,
    tree: dict | None,
    monte_carlo_paths,
    level: float,
) -> None:
    i, j = axes
    ws = problem.workspace
    ax.add_patch(
        Rectangle(
            (ws[i, 0], ws[j, 0]), ws[i, 1] - ws[i, 0], ws[j, 1] - ws[j, 0], fill=False, edgecolor="black", linewidth=1.0
        )
    )
    for role in ROLE_ORDER:
        for name, region in problem.regions.items():
            if roles[name] != role:
                continue
            style = {k: v for k, v in ROLE_STYLE[role].items() if k != "label"}
            largest, area = None, -1.0
            for piece in region.pieces:
                corners = _hull(np.asarray(piece.vertices)[:, [i, j]])
                ax.add_patch(Polygon(corners, closed=True, linewidth=1.0, zorder=1, **style))
                size = ConvexHull(corners).volume
                if size > area:
                    largest, area = corners, size
            assert largest is not None, "a region has at least one piece"
            # Inside the largest piece (convex): part of the way from its centroid to its topmost corner.
            centre = largest.mean(axis=0)
            top = largest[np.argmax(largest[:, 1])]
            ax.annotate(
                name,
                tuple(centre + 0.6 * (top - centre)),
                ha="center",
                va="top",
                fontsize=9,
                zorder=6,
                color="black",
                weight="bold",
                path_effects=LABEL_HALO,
            )
    radius = float(np.sqrt(chi2.ppf(level, df=2)))
    init = problem.initial
    pos = np.asarray(problem.system.position)
    mean0 = np.asarray(init.mean)[pos][[i, j]]
    view_pos = pos[[i, j]]
    cov0 = (np.asarray(init.covariance) + np.asarray(init.estimate_covariance))[view_pos[:, None], view_pos]
    ax.add_patch(_ellipse(mean0, cov0, radius, facecolor="none", edgecolor="black", linestyle="--", zorder=5))
    ax.plot(*mean0, marker="o", color="black", markersize=6, zorder=7)
    if tree is not None:
        for key, color in (("belief_tree", "#999999"), ("guide_tree", "#f0a030")):
            data = tree.get(key)
            if not data or not data.get("mean"):
                continue
            pts = _tree_positions(problem, np.asarray(data["mean"], dtype=float))[:, [i, j]]
            parent = np.asarray(data["parent"], dtype=int)
            child = np.flatnonzero(parent >= 0)
            # matplotlib's stubs ask for a sequence of segments; it takes a (segments, points, 2) array too (ignored)
            ax.add_collection(
                LineCollection(
                    np.stack([pts[parent[child]], pts[child]], axis=1),  # type: ignore[arg-type]
                    colors=color,
                    linewidths=0.4,
                    alpha=0.6,
                    zorder=2,
                )
            )
        if tree.get("guide_path"):
            guide = np.asarray(tree["guide_path"], dtype=float)
            guide = _tree_positions(problem, guide)[:, [i, j]]
            ax.plot(guide[:, 0], guide[:, 1], linestyle=":", color="#e08000", linewidth=1.5, zorder=3)
    if monte_carlo_paths is not None and len(monte_carlo_paths):
        paths = np.asarray(monte_carlo_paths, dtype=float)[..., [i, j]]
        ax.add_collection(LineCollection(paths, colors="#6a3d9a", linewidths=0.5, alpha=0.15, zorder=3))  # type: ignore[arg-type]
    if plan is not None and plan.first_path is not None:
        first = plan.first_path[:, [i, j]]
        ax.plot(first[:, 0], first[:, 1], linestyle="--", color="#555555", linewidth=1.2, alpha=0.8, zorder=3)
    if plan is not None:
        means, covs, states = plan.means, plan.Sigma + plan.Lambda, plan.dfa_states
        xy = means[:, pos][:, [i, j]]
        cxy = covs[:, pos[:, None], pos][:, [i, j]][:, :, [i, j]]
        colors = [STATE_COLORS[(q if q is not None else -1) % len(STATE_COLORS)] for q in states]
        ax.add_collection(
            LineCollection(np.stack([xy[:-1], xy[1:]], axis=1), colors=colors[1:], linewidths=2.2, zorder=4)  # type: ignore[arg-type]
        )
        stride = max(1, len(xy) // 12)
        for k in sorted(set(range(0, len(xy), stride)) | {len(xy) - 1}):
            ax.add_patch(
                _ellipse(xy[k], cxy[k], radius, facecolor=colors[k], edgecolor=colors[k], alpha=0.18, zorder=4)
            )
        ax.plot(*xy[-1], marker="*", color=colors[-1], markersize=12, markeredgecolor="black", zorder=7)
    ax.set_xlim(ws[i])
    ax.set_ylim(ws[j])
    ax.set_xlabel(AXIS_NAMES[i])
    ax.set_ylabel(AXIS_NAMES[j])


def _legend(roles: dict[str, str], plan: StoredPlan | None, tree: dict | None, monte_carlo_paths, level: float) -> list:
    handles: list[Artist] = [Patch(**ROLE_STYLE[r]) for r in ROLE_ORDER[::-1] if r in roles.values()]
    handles.append(
        Line2D([], [], marker="o", color="black", linestyle="--", label=f"start belief ({level:.0%} ellipse)")
    )
    if plan is not None:
        states = sorted({q for q in plan.dfa_states if q is not None})
        handles += [
            Line2D(
                [], [], color=STATE_COLORS[q % len(STATE_COLORS)], linewidth=2.2, label=f"nominal path, DFA state {q}"
            )
            for q in states
        ]
        if plan.first_path is not None:
            handles.append(
                Line2D([], [], color="#555555", linestyle="--", label=f"first plan ({len(plan.first_path) - 1} steps)")
            )
    if tree is not None:
        if tree.get("belief_tree"):
            handles.append(Line2D([], [], color="#999999", linewidth=0.8, label="belief tree"))
        if tree.get("guide_tree"):
            handles.append(Line2D([], [], color="#f0a030", linewidth=0.8, label="guide tree"))
        if tree.get("guide_path"):
            handles.append(Line2D([], [], color="#e08000", linestyle=":", label="guide path"))
    if monte_carlo_paths is not None and len(monte_carlo_paths):
        handles.append(Line2D([], [], color="#6a3d9a", alpha=0.5, label=f"Monte Carlo runs ({len(monte_carlo_paths)})"))
    return handles


def draw_problem(
    problem: Problem,
    plan: StoredPlan | None = None,
    *,
    tree: dict | None = None,
    monte_carlo_paths=None,
    view: str = "auto",
    satisfaction: tuple[float, float, float] | None = None,
) -> Figure:
    """The figure of `problem` (and `plan`, as `io.plan.load_plan` gives it): one panel in 2D,
    top and side views next to each other in 3D (or the one `view`). `monte_carlo_paths` (runs, steps, d);
    `satisfaction` the Monte Carlo fraction of runs satisfying the formula and its interval, for the title."""
    views = _views(problem, view)
    formula = plan.formula if plan is not None else None
    if formula is None:
        try:
            formula = problem.formula()
        except SpecError:
            formula = None
    try:
        roles = region_roles(problem, formula)
    except FormulaError as exc:
        raise SpecError(f"the formula does not parse: {exc.reason}", field="formula") from exc
    level = max((p.probability for p in problem.propositions.values()), default=0.95)
    fig = Figure(figsize=(6.4 * len(views) + 2.6, 6.0), layout="constrained")
    axes = fig.subplots(1, len(views), squeeze=False)[0]
    for ax, (name, pair) in zip(axes, views, strict=True):
        _draw_view(ax, problem, pair, roles, plan, tree, monte_carlo_paths, level)
        ax.set_aspect("equal" if name == "top" else "auto")
        if len(views) > 1:
            ax.set_title(name)
    fig.legend(
        handles=_legend(roles, plan, tree, monte_carlo_paths, level),
        loc="outside right upper",
        fontsize=8,
        frameon=False,
    )
    title = f"{problem.name}: {formula}" if formula else problem.name
    if plan is not None:
        title += f"  ({len(plan.nominal_controls)} steps, {'satisfying' if plan.success else 'not satisfying'})"
        if plan.mission is not None:
            title += f"; mission >= {math.floor(plan.mission * 1000) / 1000:.3f} certified"
    if satisfaction is not None:
        title += f"; Monte Carlo {satisfaction[0]:.3f} [{satisfaction[1]:.3f}, {satisfaction[2]:.3f}]"
    fig.suptitle("\n".join(textwrap.wrap(title, width=int(62 * len(views)))), fontsize=11, x=0.02, ha="left")
    return fig


def plot_problem(
    problem: Problem,
    plan: StoredPlan | None = None,
    *,
    tree: dict | None = None,
    monte_carlo_paths=None,
    view: str = "auto",
    path: str | Path,
    satisfaction: tuple[float, float, float] | None = None,
) -> Path:
    """Write the figure of `draw_problem` to `path` (PNG, SVG or PDF by suffix) atomically."""
    path = Path(path)
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise SpecError(f"unknown figure format {path.suffix!r}: use .png, .svg or .pdf", file=str(path))
    fig = draw_problem(
        problem, plan, tree=tree, monte_carlo_paths=monte_carlo_paths, view=view, satisfaction=satisfaction
    )
    buffer = io.BytesIO()
    fig.savefig(buffer, format=fmt, dpi=150)
    return atomic_write_bytes(path, buffer.getvalue())
