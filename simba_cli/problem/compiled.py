"""The compiled problem: numpy arrays checked for shape and meaning, the ProblemDefinition of simba.

`load_problem` (in `loader.py`) turns a validated problem file into these frozen objects; every other
layer reads only these, never the raw file model.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
from scipy.special import ndtr, ndtri

from simba_cli.errors import SpecError
from simba_cli.problem.model import PlannerOptions
from simba_cli.system import loewner_leq, spectral_radius


@dataclass(frozen=True)
class Atom:
    """A belief atom of the paper's section II.A: `a` (inside region(a) with probability >= p) or,
    with inside=False, the converse `a~` written `!a` ("outside region(a) with probability >= p")."""

    name: str
    inside: bool = True

    def __str__(self) -> str:
        return self.name if self.inside else f"!{self.name}"

    @classmethod
    def parse(cls, text: str) -> Atom:
        """`"a"` -> Atom("a"), `"!a"` -> Atom("a", inside=False)."""
        text = text.strip()
        return cls(text[1:].strip(), False) if text.startswith("!") else cls(text, True)


@dataclass(frozen=True, eq=False)
class Polytope:
    """A bounded convex piece {x : A x <= b} in workspace coordinates, with its vertices.

    Rows of A are unit normals, so b - A x is the signed distance to each face."""

    A: np.ndarray
    b: np.ndarray
    vertices: np.ndarray

    @property
    def dim(self) -> int:
        return self.A.shape[1]

    def contains(self, points: np.ndarray, tol: float = 0.0) -> np.ndarray:
        """Boolean mask of the rows of `points` (k x d) that lie in the closed piece."""
        pts = np.atleast_2d(points)
        return np.all(pts @ self.A.T <= self.b + tol, axis=1)


@dataclass(frozen=True, eq=False)
class Region:
    """A named region: a union of convex pieces (a single piece for box, halfspaces and vertices)."""

    name: str
    pieces: tuple[Polytope, ...]
    kind: str = "box"

    @property
    def dim(self) -> int:
        return self.pieces[0].dim

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Boolean mask of the rows of `points` (k x d) inside any piece."""
        pts = np.atleast_2d(points)
        mask = np.zeros(len(pts), dtype=bool)
        for piece in self.pieces:
            mask |= piece.contains(pts)
        return mask


@dataclass(frozen=True)
class Proposition:
    """`name` holds for a belief when P(x in region) >= probability (and `!name` when P(x not in it) >= p)."""

    name: str
    region: str
    probability: float


NOISE_RULES = ("gated", "paper")
GATE_SHARE = 20
"""The default gate is the tightest threshold's slack (1 - p) divided by this: an entry into and an exit
from a good-measurement region cost at most a gate each, so ten of them fit in the slack."""


@dataclass(frozen=True, eq=False)
class NoiseMap:
    """R(x): the R of the first listed region containing the position of x, else `default`, and the `rule` by
    which the planner's belief model picks R: "paper" (R at the nominal mean, eq. (5)) or "gated" (a region's
    R only while the belief is in it with probability >= 1 - the step's gate, the rest charged to later labels).

    `gate` is the problem's gate: as the file gives it, or by default the tightest threshold's slack / GATE_SHARE.
    `budget` is the planned allocation's (docs/noise-rules.md): without a gate in the file, the planner sets each
    step's gate to a share of what is left of the budget, the tightest threshold's slack 1 - p_max; None where
    the file fixes the gate."""

    default: np.ndarray
    entries: tuple[tuple[str, np.ndarray], ...]
    rule: str = "gated"
    gate: float = 0.0025
    budget: float | None = None

    @property
    def better(self) -> tuple[bool, ...]:
        """Per listed entry, whether it measures better than the default: its R is below the default's in the
        Loewner order and not equal to it."""
        default = np.asarray(self.default, dtype=float)
        return tuple(
            loewner_leq(np.asarray(R, dtype=float), default) and not np.allclose(R, default) for _, R in self.entries
        )


EXECUTION_RUNS = 2000
"""Runs of the execution judge (check/execution.py), the demo's Monte Carlo size: at a bound of 0.96, a literal
measured at 0.94 is below it beyond sampling error (the 99 % Clopper-Pearson interval)."""

OVERSHOOT_STEPS = 5_000
"""Steps of the closed loop's response `System.fix_overshoot` follows at most (a stable loop has decayed long
before: the response is followed until it falls below 1e-9 of the offset)."""


def _unit_directions(d: int) -> np.ndarray:
    """Unit vectors covering the circle (360 angles) or, in 3D, the sphere (a Fibonacci lattice of 600 points):
    deterministic, so the overshoot is reproducible."""
    if d == 2:
        t = np.linspace(0.0, 2 * np.pi, 360, endpoint=False)
        return np.c_[np.cos(t), np.sin(t)]
    i = np.arange(600) + 0.5
    z = 1 - 2 * i / 600
    phi = np.pi * (1 + 5**0.5) * i
    r = np.sqrt(1 - z * z)
    return np.c_[r * np.cos(phi), r * np.sin(phi), z]


@dataclass(frozen=True, eq=False)
class System:
    """Discrete-time linear system x' = A x + B u + w, z = C x + D u + v(x) with feedback gain K (eq. (1)-(2))."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    Q: np.ndarray
    K: np.ndarray
    dt: float
    position: tuple[int, ...]
    state_bounds: np.ndarray
    control_bounds: np.ndarray
    discretized: bool = False
    gain_source: str = "K"

    @property
    def n(self) -> int:
        return self.A.shape[0]

    @property
    def m(self) -> int:
        return self.B.shape[1]

    @property
    def p(self) -> int:
        return self.C.shape[0]

    @property
    def closed_loop(self) -> np.ndarray:
        """A - B K, the matrix of the Lambda recursion (eq. (8))."""
        return self.A - self.B @ self.K

    @cached_property
    def fix_overshoot(self) -> float:
        """How far the closed loop carries a position offset past the nominal: the largest -a^T pos(F^k x_a) over
        unit position directions a and steps k, x_a the state with position a and every other coordinate 0,
        F = A - BK. A fix the plan did not count on moves the estimate by the run's offset, and the controller's
        reaction is F^k of that jump: with overshoot w a run that strayed d toward a good-measurement region
        can end w d on the far side of the nominal (0 for a loop that never crosses)."""
        F, pos = self.closed_loop, list(self.position)
        directions = _unit_directions(len(pos))
        x = np.zeros((len(directions), self.n))
        x[:, pos] = directions
        worst, k = 0.0, 0
        while k < OVERSHOOT_STEPS and np.abs(x).max() > 1e-9:
            x = x @ F.T
            worst = max(worst, float(-np.einsum("ij,ij->i", x[:, pos], directions).min()))
            k += 1
        return worst

    @property
    def position_reach(self) -> np.ndarray:
        """Per workspace axis, the largest one-step move of the nominal position that the state and control
        bounds allow: |((A - I) x + B u)_i| over the bound box, i over `position` (inf where a coordinate
        that moves it is unbounded)."""
        pos = list(self.position)
        drift = (self.A - np.eye(self.n))[pos]
        reach_x = np.abs(self.state_bounds).max(axis=1)
        reach_u = np.abs(self.control_bounds).max(axis=1)
        with np.errstate(invalid="ignore"):
            terms = np.hstack([np.abs(drift) * reach_x, np.abs(self.B[pos]) * reach_u])
        terms[np.hstack([drift, self.B[pos]]) == 0.0] = 0.0
        return terms.sum(axis=1)

    @property
    def spectral_radius(self) -> float:
        return spectral_radius(self.closed_loop)


@dataclass(frozen=True, eq=False)
class InitialBelief:
    """b0: nominal mean, estimation-error covariance Sigma0 and estimate covariance Lambda0."""

    mean: np.ndarray
    covariance: np.ndarray
    estimate_covariance: np.ndarray


@dataclass(frozen=True, eq=False)
class Problem:
    """Everything a planner needs: the system, the regions, propositions, noise map, start and tasks."""

    name: str
    description: str
    path: str
    sha256: str
    workspace: np.ndarray
    system: System
    regions: dict[str, Region]
    propositions: dict[str, Proposition]
    noise: NoiseMap
    initial: InitialBelief
    formulas: dict[str, str]
    default_formula: str | None
    planner: PlannerOptions
    notes: tuple[str, ...] = field(default=())
    mission_probability: float | None = None

    @property
    def overshoot_risk(self) -> float:
        """Phi(-z / w) for the closed loop's `System.fix_overshoot` w and z = Phi^-1(p_min), the smallest
        threshold: about the chance that a run an unplanned fix carries across the nominal reaches, on the far
        side, a literal that holds z deviations away (0 when the loop never overshoots); see check/execution.py."""
        w = self.system.fix_overshoot
        if w <= 0.0 or not self.propositions:
            return 0.0
        z = float(ndtri(min(p.probability for p in self.propositions.values())))
        return float(ndtr(-z / w))

    @property
    def needs_execution_check(self) -> bool:
        """Whether a found plan must be run in simulation before it is returned: the gated rule, a noise map with
        regions (so a fix can come unplanned) and an `overshoot_risk` above the gate."""
        return self.noise.rule == "gated" and bool(self.noise.entries) and self.overshoot_risk > self.noise.gate

    @property
    def dim(self) -> int:
        return self.workspace.shape[0]

    def with_noise_rule(self, rule: str | None) -> Problem:
        """The same problem with its noise rule replaced (None: unchanged), e.g. from `--noise-rule`."""
        if rule is None or rule == self.noise.rule:
            return self
        if rule not in NOISE_RULES:
            raise SpecError(f"unknown noise rule {rule!r}: use one of {', '.join(NOISE_RULES)}", field="--noise-rule")
        return replace(self, noise=replace(self.noise, rule=rule))

    def tightened(self, factor: float) -> Problem:
        """The same problem with every proposition's slack 1 - p, and the planned allocation's budget and
        reference gate, scaled by `factor` in (0, 1]: a plan for it holds every literal of this problem, with
        room to spare (`planning.plan` with a mission target). A gate the file fixes stays."""
        propositions = {
            name: replace(prop, probability=1.0 - factor * (1.0 - prop.probability))
            for name, prop in self.propositions.items()
        }
        noise = self.noise
        if noise.budget is not None:
            noise = replace(noise, budget=factor * noise.budget, gate=factor * noise.gate)
        return replace(self, propositions=propositions, noise=noise)

    def formula_name(self, name: str | None = None) -> str:
        """The name of formula `name`, checked; the one place the default is decided: `default_formula`, else the
        only one (SpecError when several have no default)."""
        if name is None:
            name = self.default_formula or (next(iter(self.formulas)) if len(self.formulas) == 1 else None)
            if name is None:
                raise SpecError(
                    f"the problem has several formulas ({', '.join(self.formulas)}) and no "
                    "default_formula: pick one with --formula",
                    file=self.path,
                    field="formulas",
                )
        if name not in self.formulas:
            raise SpecError(
                f"no formula named {name!r}; the problem defines {', '.join(self.formulas)}",
                file=self.path,
                field="formulas",
            )
        return name

    def formula(self, name: str | None = None) -> str:
        """The LTLf text of formula `name` (default: see `formula_name`)."""
        return self.formulas[self.formula_name(name)]

    def formula_or_text(self, word: str, field: str) -> tuple[str, str | None]:
        """`word` read as a formula of this problem: the text of the formula so named and its name, or `word`
        itself and None when it is an LTLf text; SpecError (naming `field`) for a bare word that names neither a
        formula nor a proposition of the problem (a typo of one)."""
        if word in self.formulas:
            return self.formulas[word], word
        if word.isidentifier() and word not in self.propositions and word not in ("true", "false"):
            close = difflib.get_close_matches(word, [*self.formulas, *self.propositions], n=1)
            raise SpecError(
                f"{word!r} is neither a formula of the problem (it defines {', '.join(self.formulas)}) "
                f"nor one of its propositions ({', '.join(self.propositions)})"
                + (f"; did you mean {close[0]!r}?" if close else ""),
                file=self.path,
                field=field,
            )
        return word, None
