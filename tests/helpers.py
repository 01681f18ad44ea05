"""Helpers shared by the test modules: paths, the corridor's document and the check of a refused input,
waypoint-following controls, hand-made plan files, small geometry builders, a hand-built belief model and the
hypothesis strategies several modules draw from.

Test modules import from here (and take the problems from the fixtures of conftest.py); no test module
imports another one."""

from __future__ import annotations

import signal
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import yaml
from hypothesis import strategies as st
from scipy.spatial import ConvexHull
from scipy.stats import beta

from simba_cli.belief import belief_model, bounds, holds, initial_belief, propagate, risk_before, symbols
from simba_cli.cli import main
from simba_cli.logic.formula import Formula
from simba_cli.problem.compiled import NoiseMap, Polytope, Proposition, Region

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"
DATA = Path(__file__).resolve().parent / "data"
CORRIDOR = PROBLEMS / "corridor.yaml"
CORRIDOR_TEXT = CORRIDOR.read_text()

# Waypoints of a double integrator (state [p, v], |u| <= 1, dt = 0.5) through the shipped problems.
CORRIDOR_WAYPOINTS = [(5, 5), (8, 10), (12, 10), (17, 10)]  # beacon, the gap, the goal
DIRECT = [(87.5, 40), (87.5, 80), (10, 90)]  # underwater: straight up the gap
SURFACE = [(60, -30), (60, -60), (87.5, 40), (87.5, 80), (10, 90)]  # underwater: via the surface c
DRONE_WAYPOINTS = [(50, 50, 14), (10, 10, 14), (10, 10, 1.5), (75, 90, 1.5)]
TINY_RUN = [
    "--formula",
    "phi5",
    "--max-iterations",
    "1",
    "--set",
    "search_expansions=20",
    "--set",
    "guide_expansions=5",
]
"""`simba plan problems/underwater.yaml` options of a run too short to find a plan (one iteration of 20 expansions)."""


def interruptible() -> None:
    """preexec_fn for a child that a test interrupts with SIGINT: a shell that starts the tests in the
    background (`&` in a script, nohup) makes its children ignore SIGINT, and Python then installs no
    KeyboardInterrupt handler; the child gets the default disposition back."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def corridor_doc(**changes) -> dict:
    """The corridor's document with `changes` applied; a key `a__b` sets doc["a"]["b"]."""
    doc = yaml.safe_load(CORRIDOR_TEXT)
    for path, value in changes.items():
        *parents, last = path.split("__")
        node = doc
        for key in parents:
            node = node[key]
        node[last] = value
    return doc


def write_doc(tmp_path: Path, doc_or_text, name: str = "problem.yaml") -> Path:
    """A problem file in tmp_path holding the text, or the YAML of the document."""
    path = tmp_path / name
    path.write_text(doc_or_text if isinstance(doc_or_text, str) else yaml.safe_dump(doc_or_text))
    return path


def refused(capsys, path: Path, field: str, reason: str) -> str:
    """`simba validate path` exits 2 with one message naming the file, the field and the reason."""
    assert main(["validate", str(path)]) == 2
    captured = capsys.readouterr()
    message = " ".join(captured.err.split())
    assert "Traceback" not in captured.err
    assert str(path) in message, message
    assert f"{field}:" in message if field else True, message
    assert reason in message, message
    return message


def plan_args(*extra: str) -> list[str]:
    """The arguments of a short, quiet `simba plan` of the corridor."""
    return ["plan", str(CORRIDOR), "--max-iterations", "5", "-q", *extra]


def steer_through(model, x0, waypoints, speed: float = 1.5, tol: float = 0.5, dt: float = 0.5) -> np.ndarray:
    """Nominal accelerations (steps, d) that fly a d-dimensional double integrator (state [p, v]) through
    `waypoints` at `speed`, each to within `tol`."""
    x = np.array(x0, dtype=float)
    d = len(x) // 2
    controls = []
    for target in np.asarray(waypoints, dtype=float):
        while (dist := np.linalg.norm(target - x[:d])) >= tol:
            wanted = (target - x[:d]) / dist * min(speed, dist)
            u = np.clip((wanted - x[d:]) / dt, -1.0, 1.0)
            controls.append(u)
            x = model.dynamics.A @ x + model.dynamics.B @ u
    return np.array(controls)


def handmade_plan(problem, controls: np.ndarray, formula: str) -> dict:
    """A plan file's dict (the JSON fields of `io.plan.plan_document`) built from the belief layer and the
    DFA directly, without the planner: one control segment per step, beliefs from `propagate`, labels, DFA
    states after each label, and under the gated noise rule the risk (bounds less the risk accumulated before
    each step). `io.plan.stored_plan` turns it into the StoredPlan the checks take."""
    from simba_cli.logic import problem_dfa

    model = belief_model(problem)
    b0 = initial_belief(problem)
    path = propagate(model, b0, controls)
    means = np.concatenate([b0.mean[None], path.means])
    Sigma = np.concatenate([b0.Sigma[None], path.Sigma])
    Lambda = np.concatenate([b0.Lambda[None], path.Lambda])
    risk = np.concatenate([[0.0], path.risk])
    before = risk_before(0.0, risk) if problem.noise.rule == "gated" else None
    p_in, p_out = bounds(model, means, Sigma + Lambda, before)
    labels = symbols(model, *holds(model, p_in, p_out))
    dfa = problem_dfa(problem, formula)[0]
    states = dfa.run(labels)[1:]
    steps = [
        {
            "k": k,
            "nominal_state": means[k].tolist(),
            "nominal_control": controls[k].tolist() if k < len(controls) else None,
            "Sigma": Sigma[k].tolist(),
            "Lambda": Lambda[k].tolist(),
            "risk": float(risk[k]),
            "dfa_state": int(states[k]),
            "symbol": sorted(str(a) for a in labels[k]),
            "bounds": {
                name: {"inside": float(p_in[k, j]), "outside": float(p_out[k, j])}
                for j, name in enumerate(model.propositions)
            },
        }
        for k in range(len(means))
    ]
    return {
        "format_version": 2,
        "problem": problem.name,
        "problem_sha256": problem.sha256,
        "formula": formula,
        "planner": "steer",
        "seed": 0,
        "noise_rule": problem.noise.rule,
        "gate": problem.noise.gate,
        "options": {},
        "success": states[-1] in dfa.accepting,
        "time_s": 0.0,
        "iterations": 0,
        "belief_tree_size": 0,
        "guide_tree_size": 0,
        "guide_found": False,
        "controls": [{"u_check": u.tolist(), "steps": 1} for u in controls],
        "steps": steps,
    }


def waypoint_plan(problem, waypoints, formula: str | None = None) -> dict:
    """`handmade_plan` of the controls that fly `problem`'s start through `waypoints`."""
    controls = steer_through(belief_model(problem), problem.initial.mean, waypoints)
    return handmade_plan(problem, controls, problem.formula() if formula is None else formula)


# ---------------------------------------------------------------------------------------------- geometry


def box(lo, hi) -> Polytope:
    """The axis-aligned box [lo, hi] as a piece (unit normals, 2^d corner vertices)."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    d = len(lo)
    A = np.vstack([np.eye(d), -np.eye(d)])
    corners = np.array(np.meshgrid(*zip(lo, hi, strict=True))).reshape(d, -1).T
    return Polytope(A, np.concatenate([hi, -lo]), corners)


def polygon(points: np.ndarray) -> Polytope:
    """The convex hull of points as a piece; scipy's hull equations have unit outward normals."""
    hull = ConvexHull(points)
    return Polytope(hull.equations[:, :-1], -hull.equations[:, -1], points[hull.vertices])


def model_for(regions: dict[str, tuple[Polytope, ...]], n: int, position: tuple[int, ...], probability=0.95):
    """A belief model over `regions` for an n-state system whose workspace coordinates are `position`."""
    eye = np.eye(n)
    system = SimpleNamespace(A=eye, B=eye[:, :1], C=eye, Q=eye, K=np.zeros((1, n)), closed_loop=eye, position=position)
    problem = SimpleNamespace(
        system=system,
        noise=NoiseMap(eye, ()),
        regions={name: Region(name, pieces) for name, pieces in regions.items()},
        propositions={name: Proposition(name, name, probability) for name in regions},
    )
    return belief_model(problem)


def random_spd(rng: np.random.Generator, d: int, scale: float) -> np.ndarray:
    M = rng.normal(size=(d, d))
    return scale * (M @ M.T / d + 0.05 * np.eye(d))


def mc_upper(hits: np.ndarray, samples: int, alpha: float = 1e-7) -> np.ndarray:
    """One-sided Clopper-Pearson upper confidence limit of a binomial proportion (about 5 standard errors
    for mid-range p; exact for counts near 0, where mean + 3 SE undercovers)."""
    return np.where(hits >= samples, 1.0, beta.ppf(1 - alpha, hits + 1, samples - hits))


# ---------------------------------------------------------------------------------------------- strategies


@st.composite
def scenes(draw):
    """A region (1-3 pieces: boxes or random convex polygons, 2D or 3D boxes) and 8 Gaussians near its pieces."""
    seed = draw(st.integers(0, 2**32 - 1))
    d = draw(st.sampled_from([2, 2, 3]))
    kinds = draw(st.lists(st.sampled_from(["box", "polygon"] if d == 2 else ["box"]), min_size=1, max_size=3))
    rng = np.random.default_rng(seed)
    pieces = []
    for kind in kinds:
        center = rng.uniform(-5, 5, size=d)
        if kind == "box":
            half = rng.uniform(0.2, 4, size=d)
            pieces.append(box(center - half, center + half))
        else:
            pieces.append(polygon(center + rng.normal(size=(int(rng.integers(3, 9)), 2)) * rng.uniform(0.5, 4)))
    scale = draw(st.sampled_from([0.01, 0.3, 3.0, 30.0]))
    anchors = np.array([piece.vertices.mean(axis=0) for piece in pieces])[rng.integers(0, len(pieces), size=8)]
    mus = anchors + rng.normal(size=(8, d)) * rng.uniform(0.5, 6, size=(8, 1))
    Ss = np.stack([random_spd(rng, d, scale * rng.uniform(0.2, 2)) for _ in range(8)])
    return seed, pieces, mus, Ss


def formulas(props: tuple[str, ...]):
    """Random LTLf formula trees over `props` with every operator of the parser (up to 6 leaves)."""
    leaves = st.sampled_from([Formula("ap", name=p) for p in props] + [Formula("true"), Formula("false")])
    unary = ("not", "X", "N", "F", "G")
    binary = ("and", "or", "xor", "implies", "equiv", "U", "R", "W", "M")

    def extend(children):
        return st.one_of(
            st.builds(lambda op, c: Formula(op, (c,)), st.sampled_from(unary), children),
            st.builds(lambda op, a, b: Formula(op, (a, b)), st.sampled_from(binary), children, children),
        )

    return st.recursive(leaves, extend, max_leaves=6)
