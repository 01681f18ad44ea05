"""The problem-file model (pydantic v2): structure and per-field meaning. Its docs feed the JSON Schema.

This layer checks types and local constraints; `loader.build_problem` checks what needs several fields
at once (matrix sizes against n, m, p, stability, region geometry) and compiles numpy arrays.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, WithJsonSchema, field_validator, model_validator


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


MAX_DIMENSION = 32
"""The state, control and measurement dimensions n, m, p are at most 32 (a belief holds two n x n matrices per
tree vertex; the shipped problems have n = 4 and 6); so is the size of a matrix shorthand."""


def _expand_matrix(value: Any) -> Any:
    """Matrix shorthand -> nested list: `{diag: [...]}`, `{identity: n}`, `{scaled_identity: [n, s]}`."""
    if isinstance(value, dict):
        if len(value) != 1:
            raise ValueError("a matrix shorthand has exactly one key: diag, identity or scaled_identity")
        ((key, arg),) = value.items()
        if key == "diag":
            if not isinstance(arg, list) or not arg or not all(_is_number(x) for x in arg):
                raise ValueError("diag takes a non-empty list of numbers")
            if len(arg) > MAX_DIMENSION:
                raise ValueError(f"diag takes at most {MAX_DIMENSION} numbers (the dimension limit), got {len(arg)}")
            return [[float(arg[i]) if i == j else 0.0 for j in range(len(arg))] for i in range(len(arg))]
        if key == "identity":
            n = _positive_int(arg, "identity")
            return [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
        if key == "scaled_identity":
            if not isinstance(arg, list) or len(arg) != 2:
                raise ValueError("scaled_identity takes [n, s]")
            if not _is_number(arg[1]):
                raise ValueError(f"scaled_identity takes [n, s] with a number s, got {arg[1]!r}")
            n, s = _positive_int(arg[0], "scaled_identity"), float(arg[1])
            return [[s if i == j else 0.0 for j in range(n)] for i in range(n)]
        raise ValueError(f"unknown matrix shorthand {key!r}: use diag, identity or scaled_identity")
    if isinstance(value, list):
        if not value:
            raise ValueError("a matrix needs at least one row")
        if not all(isinstance(row, list) for row in value):
            raise ValueError("a matrix is a list of rows (a list of lists), e.g. [[1, 0], [0, 1]]")
        widths = {len(row) for row in value}
        if len(widths) != 1 or 0 in widths:
            raise ValueError(f"matrix rows have different or zero lengths: {sorted(widths)}")
        return value
    raise ValueError("expected a matrix: a list of rows, {diag: [...]}, {identity: n} or {scaled_identity: [n, s]}")


def _is_number(x: Any) -> bool:
    """A number a matrix may hold (pydantic's float rules: int, float or numeric text, not bool)."""
    if isinstance(x, bool):
        return False
    if isinstance(x, (int, float)):
        return True
    if isinstance(x, str):
        try:
            float(x)
        except ValueError:
            return False
        return True
    return False


def _positive_int(arg: Any, key: str) -> int:
    if isinstance(arg, bool) or not isinstance(arg, int) or arg < 1:
        raise ValueError(f"{key} takes a positive whole number, got {arg!r}")
    if arg > MAX_DIMENSION:
        raise ValueError(f"{key} takes a size of at most {MAX_DIMENSION} (the dimension limit), got {arg}")
    return arg


_MATRIX_SCHEMA = {
    "description": "A matrix: a list of rows, or a shorthand {diag: [...]}, {identity: n}, {scaled_identity: [n, s]}.",
    "anyOf": [
        {"type": "array", "items": {"type": "array", "items": {"type": "number"}}},
        {
            "type": "object",
            "properties": {"diag": {"type": "array", "items": {"type": "number"}}},
            "required": ["diag"],
            "additionalProperties": False,
        },
        {
            "type": "object",
            "properties": {"identity": {"type": "integer", "minimum": 1}},
            "required": ["identity"],
            "additionalProperties": False,
        },
        {
            "type": "object",
            "properties": {
                "scaled_identity": {
                    "type": "array",
                    "prefixItems": [{"type": "integer", "minimum": 1}, {"type": "number"}],
                    "minItems": 2,
                    "maxItems": 2,
                }
            },
            "required": ["scaled_identity"],
            "additionalProperties": False,
        },
    ],
}

Matrix = Annotated[list[list[float]], BeforeValidator(_expand_matrix), WithJsonSchema(_MATRIX_SCHEMA)]
Interval = Annotated[tuple[float, float], Field(description="[low, high]")]


class Workspace(_Strict):
    """The bounded workspace W in R^d, d in {2, 3}."""

    bounds: list[Interval] = Field(
        min_length=2, max_length=3, description="One [low, high] per workspace dimension (2 or 3 of them)."
    )


class SystemSpec(_Strict):
    """Linear motion and measurement model x' = A x + B u + w, z = C x + D u + v(x) (paper eq. (1))."""

    A: Matrix = Field(description="State matrix (n x n); discrete-time unless continuous is true.")
    B: Matrix = Field(description="Input matrix (n x m).")
    C: Matrix = Field(description="Measurement matrix (p x n).")
    D: Matrix | None = Field(default=None, description="Feed-through matrix (p x m); default zeros.")
    Q: Matrix = Field(description="Process-noise covariance (n x n, symmetric positive semi-definite).")
    dt: float = Field(
        gt=0,
        allow_inf_nan=False,
        description="Seconds per time step (the discretization step when continuous); finite.",
    )
    position: list[int] = Field(
        min_length=2,
        max_length=3,
        description="The state indices that map onto the workspace dimensions, in workspace order.",
    )
    state_bounds: list[Interval | None] | None = Field(
        default=None,
        description="n pairs [low, high]; null (or omitting the list) gives the workspace for position "
        "entries and no bound for the others.",
    )
    control_bounds: list[Interval] = Field(
        min_length=1, description="m pairs [low, high] bounding the nominal control; m is their count."
    )
    continuous: bool = Field(
        default=False,
        description="If true, A, B and Q are continuous-time and are discretized with a zero-order hold "
        "(Q by Van Loan's method) at dt.",
    )

    @field_validator("control_bounds", mode="before")
    @classmethod
    def _no_null_control_bound(cls, value):
        """A null entry is a state bound's "none"; a control needs its pair (an unbounded one: [-.inf, .inf])."""
        if isinstance(value, list):
            for i, entry in enumerate(value):
                if entry is None:
                    raise ValueError(
                        f"entry {i} is null: every control needs [low, high] (write [-.inf, .inf] "
                        "for an unbounded one; null means no bound only in state_bounds)"
                    )
        return value


class LqrSpec(_Strict):
    """Weights of a discrete-time LQR; K solves the discrete algebraic Riccati equation."""

    Q: Matrix = Field(description="State weight (n x n, symmetric positive semi-definite).")
    R: Matrix = Field(description="Input weight (m x m, symmetric positive definite).")


class ControllerSpec(_Strict):
    """The trajectory-following feedback u = u_check - K (x_hat - x_check) (paper eq. (2)): K or LQR weights."""

    K: Matrix | None = Field(default=None, description="Feedback gain (m x n).")
    lqr: LqrSpec | None = Field(default=None, description="LQR weights from which K is computed.")

    @model_validator(mode="after")
    def _one_of(self) -> ControllerSpec:
        if (self.K is None) == (self.lqr is None):
            raise ValueError("give exactly one of K or lqr")
        return self


class NoiseEntry(_Strict):
    """Measurement noise R used while the position lies in `region`."""

    region: str = Field(description="Name of a region defined under regions.")
    R: Matrix = Field(description="Measurement-noise covariance there (p x p, symmetric positive definite).")


class MeasurementNoise(_Strict):
    """The state-dependent measurement noise R(x): the first listed region containing x wins, else default."""

    default: Matrix = Field(description="R outside every listed region (p x p, symmetric positive definite).")
    regions: list[NoiseEntry] = Field(default_factory=list, description="Ordered list of {region, R}.")
    rule: Literal["gated", "paper"] = Field(
        default="gated",
        description="How the planner's belief model picks R at each step. gated (default): a region's R only "
        "while the belief's predicted state is in the region with probability at least 1 - gate; the "
        "leftover chance that it is not is charged to every later label, so the labels hold when "
        "the robot runs the plan (docs/noise-rules.md). paper: R at the nominal mean (the paper's "
        "eq. (5)), which is optimistic where a path grazes a region's border.",
    )
    gate: float | None = Field(
        default=None,
        gt=0,
        lt=0.5,
        description="gated rule: the largest chance, per step, that the state is outside the region whose R the "
        "model uses, fixed for every step. Default: none, the planned allocation: each step's gate is a share "
        "of what is left of the budget 1 - (the largest proposition threshold), chosen by the search "
        "(docs/noise-rules.md).",
    )

    @model_validator(mode="before")
    @classmethod
    def _replaced(cls, data: Any) -> Any:
        if isinstance(data, dict) and "confidence" in data:
            raise ValueError(
                "'confidence' was replaced by the gated noise rule (rule: gated, the default, with an "
                "optional gate); remove the key"
            )
        return data


class HalfspacesSpec(_Strict):
    """A convex polytope {x : A x <= b}."""

    A: Matrix = Field(description="Face normals, one row per half-space (k x d).")
    b: list[float] = Field(description="Offsets (k).")


class ShapeSpec(_Strict):
    """A region's shape: exactly one of box, halfspaces, vertices (convex pieces) or union (of convex pieces)."""

    box: list[Interval] | None = Field(default=None, description="One [low, high] per workspace dimension.")
    halfspaces: HalfspacesSpec | None = Field(default=None, description="{A, b} with A x <= b.")
    vertices: list[list[float]] | None = Field(
        default=None,
        description="A convex polygon's corners in order (2D) or points whose convex hull is the piece (3D).",
    )
    union: list[ShapeSpec] | None = Field(default=None, description="Convex pieces whose union is the region.")

    @model_validator(mode="after")
    def _one_of(self) -> ShapeSpec:
        given = [k for k in ("box", "halfspaces", "vertices", "union") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(
                "a shape has exactly one of box, halfspaces, vertices or union"
                + (f" (got {', '.join(given)})" if given else "")
            )
        if self.union is not None:
            if not self.union:
                raise ValueError("union needs at least one piece")
            if any(piece.union is not None for piece in self.union):
                raise ValueError("union pieces must be convex shapes (box, halfspaces or vertices), not unions")
        return self


class PropositionSpec(_Strict):
    """Literal `a` holds iff P(x in region) >= probability; `!a` (in NNF) iff P(x not in region) >= probability."""

    region: str = Field(description="Name of a region defined under regions.")
    probability: float = Field(default=0.95, gt=0.5, lt=1.0, description="Threshold p, 0.5 < p < 1.")


class InitialBeliefSpec(_Strict):
    """The initial belief b0 = N(mean, covariance + estimate_covariance)."""

    mean: list[float] = Field(description="Nominal initial state (n).")
    covariance: Matrix = Field(description="Sigma0, estimation-error covariance (n x n, PSD).")
    estimate_covariance: Matrix | None = Field(
        default=None, description="Lambda0, covariance of the estimate (n x n, PSD); default zeros."
    )


MAX_SECONDS = 86_400.0
"""Time bounds (time_limit, guide_time, search_time) are at most a day."""
MAX_EXTENSION_STEPS = 1_000
"""An extension (min_steps, max_steps, guide_max_steps) is at most 1,000 steps."""
MAX_BATCH = 1_024
MAX_EXPANSIONS = 100_000
"""Expansions per iteration of a layer (guide_expansions, search_expansions)."""
MAX_PLAN_STEPS = 100_000
"""A plan holds at most 100,000 steps (a plan file's control segments expand to at most that many controls, and
`simba steer` gives up past it); the longest plans of the shipped problems have about 1,500."""
BATCH_BUDGET = 1 << 20
"""batch_size x max(max_steps, guide_max_steps) x n^2 is at most 2^20 (1,048,576): one batched propagation then
holds at most 8 MiB per covariance array (a drone run at the limit peaked at about 350 MB)."""
ABS_CELLS_BUDGET = 100_000
"""abs_cells^d (the abs-based planner's grid cells) is at most 100,000."""


def _seconds(default: float, description: str):
    return Field(default=default, gt=0, le=MAX_SECONDS, allow_inf_nan=False, description=description)


class PlannerOptions(_Strict):
    """Planner defaults for this problem; every field can be overridden from the command line (`--set`). Each has
    a range (docs/problem-format.md, "Limits") so that no setting can make a run allocate without bound.

    Options left null are derived from the problem when a run starts (`planning.space.resolve_options`): from
    the workspace's largest side L and the position's one-step reach r (the largest move the state and
    control bounds allow per step, on the slowest axis), so that the defaults scale with the problem."""

    time_limit: float = _seconds(60.0, "Overall wall-clock limit in seconds (at most 86,400).")
    guide_time: float = _seconds(1.0, "Guide-layer time bound per iteration (s, at most 86,400).")
    search_time: float = _seconds(4.0, "Belief-search time bound per iteration (s, at most 86,400).")
    bias_probability: float = Field(
        default=0.5, ge=0, le=1, description="Probability pr that a sample is drawn near the guide segment."
    )
    bias_decay: float = Field(
        default=0.5,
        ge=0,
        le=1,
        description="Factor on pr after each iteration whose belief search brings no vertex closer to acceptance "
        "(pr is restored when one comes closer); 1 keeps pr fixed, as in the paper.",
    )
    restart_after: int = Field(
        default=4,
        ge=0,
        le=1_000_000,
        description="Iterations that spend risk without bringing a vertex closer to acceptance after which the "
        "search starts a new tree; each restart doubles the count the next one waits for (0: never; at most "
        "1,000,000).",
    )
    guide_radius: float | None = Field(
        default=None,
        gt=0,
        allow_inf_nan=False,
        description="Initial half-width d of the guided sampling box (default L / 20).",
    )
    guide_radius_growth: float | None = Field(
        default=None,
        ge=0,
        allow_inf_nan=False,
        description="Increase of d after every guide_radius_every guided samples (default d / 700).",
    )
    guide_radius_every: int = Field(
        default=30, ge=1, le=1_000_000, description="Guided samples between increases of d (at most 1,000,000)."
    )
    guide_max_steps: int | None = Field(
        default=None,
        ge=1,
        le=MAX_EXTENSION_STEPS,
        description="Maximum steps of one guide-tree extension (default L / (8 r), 5 to 200; at most 1,000).",
    )
    min_steps: int = Field(
        default=1,
        ge=1,
        le=MAX_EXTENSION_STEPS,
        description="Minimum steps of one belief-tree extension (at most max_steps).",
    )
    max_steps: int | None = Field(
        default=None,
        ge=1,
        le=MAX_EXTENSION_STEPS,
        description="Maximum steps of one belief-tree extension (default L / (3 r), 5 to 200; at most 1,000).",
    )
    goal_bias: float = Field(default=0.05, ge=0, le=1, description="Probability of sampling inside a target region.")
    covariance_bias: float = Field(
        default=0.5,
        ge=0,
        le=1,
        description="Probability that a sample asks, per workspace axis, for a belief at most as spread as a random "
        "level between the tightest and the widest of its DFA state's vertices (log-uniform): the "
        "nearest such vertex is extended, so well-localized vertices grow toward every part of the "
        "workspace.",
    )
    steer_lookahead: float | None = Field(
        default=None,
        gt=0,
        allow_inf_nan=False,
        description="Distance (workspace units) of the steering reference ahead of the nominal position; it sets "
        "the cruise speed (default: 3/4 of the largest look-ahead, up to L / 5, whose straight steered "
        "runs keep the state bounds).",
    )
    batch_size: int = Field(
        default=32,
        ge=1,
        le=MAX_BATCH,
        description="Expansions propagated together in one batched belief call (at most 1,024; with the extension "
        "length and n also bounded by batch_size x max(max_steps, guide_max_steps) x n^2 <= 2^20).",
    )
    guide_expansions: int = Field(
        default=100,
        ge=1,
        le=MAX_EXPANSIONS,
        description="Guide-layer expansions per iteration when --max-iterations replaces time bounds (at most "
        "100,000).",
    )
    search_expansions: int = Field(
        default=400,
        ge=1,
        le=MAX_EXPANSIONS,
        description="Belief-search expansions per iteration when --max-iterations replaces time bounds (at most "
        "100,000).",
    )
    abs_cells: int = Field(
        default=20,
        ge=2,
        le=ABS_CELLS_BUDGET,
        description="Grid cells per workspace dimension of the abs-based planner (abs_cells^d at most 100,000).",
    )
    optimize: bool = Field(
        default=False,
        description="After the first plan, keep improving it (cheaper by `cost`, each one re-checked) until the time "
        "limit or optimize_time (docs/optimize.md); false returns the first plan found.",
    )
    optimize_time: float | None = Field(
        default=None,
        gt=0,
        le=MAX_SECONDS,
        allow_inf_nan=False,
        description="With optimize: seconds of improvement after the first plan (default: until time_limit).",
    )
    cost: Literal["steps", "length", "effort", "risk"] = Field(
        default="steps",
        description="What optimize lowers: the plan's duration in steps, its nominal path length, its control "
        "effort (sum of squared nominal controls), or the risk the gated rule charged.",
    )

    @model_validator(mode="after")
    def _ordered(self) -> PlannerOptions:
        if self.max_steps is not None and self.min_steps > self.max_steps:
            raise ValueError(f"min_steps ({self.min_steps}) must not exceed max_steps ({self.max_steps})")
        return self


def planner_budget_problems(options: PlannerOptions, n: int, d: int) -> list[tuple[str, str]]:
    """(option, what is wrong) for the limits that depend on the problem: the batch budget over the state
    dimension n and the abs-based grid over the workspace dimension d. Empty when the options fit. Extension
    lengths left null (derived when a run starts) are checked then, by `planning.space.resolve_options`."""
    out = []
    max_steps, guide_steps = options.max_steps or 0, options.guide_max_steps or 0
    steps = max(max_steps, guide_steps)
    cells = options.batch_size * steps * n * n
    if cells > BATCH_BUDGET:
        which = "max_steps" if max_steps >= guide_steps else "guide_max_steps"
        out.append(
            (
                "batch_size",
                f"batch_size x {which} x n^2 = {options.batch_size} x {steps} x {n * n} = "
                f"{cells:,} exceeds the limit {BATCH_BUDGET:,} (one batch's beliefs would need "
                f"more than 8 MiB per array): lower batch_size or {which}",
            )
        )
    if options.abs_cells**d > ABS_CELLS_BUDGET:
        out.append(
            (
                "abs_cells",
                f"abs_cells^{d} = {options.abs_cells**d:,} grid cells exceeds the limit "
                f"{ABS_CELLS_BUDGET:,}: at most {int(ABS_CELLS_BUDGET ** (1 / d) + 1e-9)} cells per "
                "dimension",
            )
        )
    return out


class ProblemFile(_Strict):
    """A simba problem: system, noise map, regions, probabilistic propositions, start belief and LTLf tasks."""

    name: str = Field(min_length=1, description="Short name of the problem.")
    description: str = Field(default="", description="What the problem models.")
    workspace: Workspace
    system: SystemSpec
    controller: ControllerSpec
    measurement_noise: MeasurementNoise
    regions: dict[str, ShapeSpec] = Field(description="Region name -> shape.")
    propositions: dict[str, PropositionSpec] = Field(description="Proposition name -> {region, probability}.")
    initial_belief: InitialBeliefSpec
    formulas: dict[str, str] = Field(min_length=1, description="Formula name -> LTLf text over the propositions.")
    default_formula: str | None = Field(default=None, description="The formula `simba plan` uses without --formula.")
    mission_probability: float | None = Field(
        default=None,
        gt=0.0,
        lt=1.0,
        allow_inf_nan=False,
        description="Plan so that the certified chance that the whole run satisfies the formula is at least this "
        "(docs/mission.md); `simba plan --mission P` overrides it. Null: the per-literal thresholds only.",
    )
    planner: PlannerOptions = Field(default_factory=PlannerOptions, description="Planner defaults.")
