"""The plan-file model (pydantic v2): structure, types and per-field meaning. Its docs feed the JSON Schema
(schemas/plan.schema.json), so the schema, the writers and the reader cannot drift apart.

Every JSON plan simba writes is validated with `PlanFile` before it is written, and every plan read back is
validated with it first (`plan_file`); `io.plan.stored_plan` then checks what needs the problem (the problem's
hash, the formula, shapes against n and m, the propositions, the step numbers) and builds the arrays.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, ValidationError, model_validator

from simba_cli.errors import SpecError
from simba_cli.planning import PLANNERS
from simba_cli.problem.compiled import NOISE_RULES
from simba_cli.problem.loader import allowed_keys, field_path, quoted, unknown_key
from simba_cli.problem.model import MAX_PLAN_STEPS

FORMAT_VERSION = 3
PLAN_SOURCES = (*PLANNERS, "steer")
"""What a plan file's `planner` names: one of the planners, or steer (`simba steer`'s plan through waypoints)."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


def _finite(x: Any) -> bool:
    """A finite JSON number: not a bool, not text, not an integer beyond the float range."""
    if isinstance(x, bool) or not isinstance(x, int | float):
        return False
    try:
        return math.isfinite(x)
    except OverflowError:
        return False


# The before-validators below check a field whole, so that a message names the field (not an entry of it) and
# says what the field expects; the schema comes from the type each one wraps.


def _vector(value: Any) -> Any:
    if not isinstance(value, list):
        raise ValueError(f"expected a list of numbers, got {quoted(value)}")
    _numbers(value, "")
    return value


def _matrix(value: Any) -> Any:
    if not isinstance(value, list) or not all(isinstance(row, list) for row in value):
        raise ValueError(f"expected a list of rows of numbers, got {quoted(value)}")
    if len({len(row) for row in value}) > 1:
        raise ValueError(f"expected rows of one length, got rows of {sorted({len(row) for row in value})} numbers")
    for i, row in enumerate(value):
        _numbers(row, f"[{i}]")
    return value


def _numbers(values: list, where: str) -> None:
    for j, x in enumerate(values):
        if not _finite(x):
            raise ValueError(f"entries must be finite numbers, got {quoted(x)} at {where}[{j}]")


def _ltlf(value: Any) -> Any:
    if not isinstance(value, str):
        raise ValueError(f"expected the LTLf text, got {quoted(value)}")
    return value


def _atoms(value: Any) -> Any:
    if not isinstance(value, list) or not all(isinstance(text, str) for text in value):
        raise ValueError(f'expected a list of atoms such as ["a", "!b"], got {quoted(value)}')
    return value


def _bounds(value: Any) -> Any:
    if not isinstance(value, dict) or not all(isinstance(pair, dict) for pair in value.values()):
        raise ValueError(f"expected {{proposition: {{inside, outside}}}}, got {quoted(value)}")
    return value


def _version(value: Any) -> Any:
    if isinstance(value, bool) or value not in range(1, FORMAT_VERSION + 1):
        raise ValueError(f"this simba reads plan format versions 1 to {FORMAT_VERSION}, got {quoted(value)}")
    return value


def _steps(value: Any) -> Any:
    if not isinstance(value, list) or not value:
        raise ValueError("expected a non-empty list of steps")
    if len(value) > MAX_PLAN_STEPS + 1:
        raise ValueError(
            f"the plan has {len(value):,} steps; the limit is {MAX_PLAN_STEPS + 1:,} (k = 0 .. {MAX_PLAN_STEPS:,})"
        )
    return value


def segment_steps(segments, limit: int = MAX_PLAN_STEPS) -> list[int]:
    """The steps of each control segment, (u_check, steps) or {u_check, steps}; ValueError for a segment whose steps
    are not a whole number of at least one, or for segments that add up to more than `limit` steps."""
    out, total = [], 0
    for i, seg in enumerate(segments):
        steps = seg["steps"] if isinstance(seg, dict) else seg[1]
        if isinstance(steps, bool | np.bool_) or not isinstance(steps, int | np.integer):
            raise ValueError(f"segment {i}: steps must be a whole number, got {steps!r}")
        if steps < 1:
            raise ValueError(f"segment {i} has {steps} steps; each segment needs at least one")
        total += int(steps)
        if total > limit:
            raise ValueError(f"the segments add up to more than {limit:,} steps (the limit of a plan)")
        out.append(int(steps))
    return out


def _segments(value: Any) -> Any:
    """The `controls` list checked whole, so that a message names the segment and the field stays `controls`."""
    if not isinstance(value, list) or not all(isinstance(seg, dict) for seg in value):
        raise ValueError("expected a list of {u_check, steps} segments")
    for seg in value:
        for key in ("u_check", "steps"):
            if key not in seg:
                raise ValueError(f"a segment misses {key!r}")
    segment_steps(value)
    for i, seg in enumerate(value):
        u = seg["u_check"]
        if not isinstance(u, list) or not all(_finite(x) for x in u):
            raise ValueError(f"segment {i}: u_check entries must be finite numbers, got {quoted(u)}")
    return value


Vector = Annotated[list[float], BeforeValidator(_vector)]
Matrix = Annotated[list[list[float]], BeforeValidator(_matrix)]
Probability = Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)]
Count = Annotated[int, Field(ge=0)]


class ControlSegment(_Strict):
    """A nominal control held for a number of steps."""

    u_check: list[float] = Field(description="The nominal control u_check (m).")
    steps: int = Field(ge=1, description="How many steps it is held.")


class PropositionBounds(_Strict):
    """Lower bounds on the chance that the executed closed loop is inside and outside a proposition's region."""

    inside: Probability = Field(description="Lower bound on P(inside).")
    outside: Probability = Field(description="Lower bound on P(outside).")


class PlanStep(_Strict):
    """The belief after step k (k = 0 is the initial belief)."""

    k: int = Field(ge=0, description="Time step.")
    nominal_state: Vector = Field(description="Nominal mean x_check_k (n).")
    nominal_control: Vector | None = Field(
        description="Control u_check_k applied from step k to k+1; null on the last step."
    )
    Sigma: Matrix = Field(description="Estimation-error covariance Sigma_k (n x n).")
    Lambda: Matrix = Field(description="Covariance Lambda_k of the state estimate around the nominal (n x n).")
    risk: float = Field(
        ge=0,
        allow_inf_nan=False,
        description="Upper bound on the chance that the executed closed loop has left the belief model by this "
        "step's measurement (gated noise rule); the next step's bounds subtract it. 0 under the paper's "
        "rule.",
    )
    gate: float | None = Field(
        ge=0,
        le=1,
        allow_inf_nan=False,
        description="The gated rule's gate at this step's measurement (k >= 1): the largest chance that the state "
        "gets a worse R than the model uses, which decides the R (docs/noise-rules.md). The planned allocation "
        "sets it per step; null at k = 0 and under the paper's rule. A format-2 plan's steps have the file's gate.",
    )
    dfa_state: int | None = Field(description="DFA state after reading this step's symbol (null past a failure).")
    symbol: Annotated[list[str], BeforeValidator(_atoms)] = Field(
        description="Atoms that hold: `a` (inside with its probability) or `!a` (outside)."
    )
    bounds: Annotated[dict[str, PropositionBounds], BeforeValidator(_bounds)] = Field(
        description="Per proposition: lower bounds on P(inside), P(outside) for the executed closed loop "
        "(docs/noise-rules.md)."
    )


class ExecutionRecord(_Strict):
    """The execution judge's verdict (`check.execution`) from Monte Carlo runs with the realistic filter."""

    runs: int = Field(ge=1, description="Simulated runs of the closed loop.")
    refused: bool = Field(description="Whether a literal of the formula fell below its bound, refusing the plan.")
    shortfalls: Count = Field(description="How many of the formula's literals fell short.")


class MissionRecord(_Strict):
    """The certified mission bound (`check.mission`, docs/mission.md): P(the executed trace satisfies the formula)
    >= probability, in the execution model of the plan's noise rule."""

    probability: float = Field(ge=0, le=1, allow_inf_nan=False, description="The certified lower bound.")
    target: float | None = Field(
        default=None,
        gt=0,
        lt=1,
        allow_inf_nan=False,
        description="The mission target planned for (--mission), or null.",
    )
    failure: float = Field(ge=0, allow_inf_nan=False, description="Hunter's bound on the relied-on literals' failures.")
    boole: float = Field(ge=0, allow_inf_nan=False, description="Boole's bound on the same union (never smaller).")
    risk: float = Field(ge=0, allow_inf_nan=False, description="The gated rule's risk before the last relied-on step.")
    last_step: Count = Field(description="The last step the bound relies on.")
    rule: Literal[NOISE_RULES] = Field(  # type: ignore[valid-type]  # pydantic reads the tuple as the literals
        description="The noise rule whose execution model the bound is for."
    )
    relied: Count = Field(description="How many (step, literal) pairs the bound relies on.")
    failures: dict[str, float] = Field(description="Per literal, its relied-on steps' summed failure bounds (Boole).")


class CostRecord(_Strict):
    """The plan's cost (`planning.cost`, docs/optimize.md) and, under --optimize, its improvement over time."""

    objective: Literal["steps", "length", "effort", "risk"] = Field(description="What the cost measures.")
    value: float = Field(ge=0, allow_inf_nan=False, description="The plan's cost.")
    first: float = Field(ge=0, allow_inf_nan=False, description="The first plan's cost (the same without --optimize).")
    history: list[Annotated[list[float], Field(min_length=2, max_length=2)]] = Field(
        description="The best cost over time: [seconds since the run started, cost], the first plan first."
    )
    candidates: Count = Field(description="Candidate plans the improvement checked (0 without --optimize).")
    first_path: list[list[Annotated[float, Field(allow_inf_nan=False)]]] | None = Field(
        default=None,
        description="Under --optimize, the first plan's nominal positions (steps 0..N), which `simba plot` draws.",
    )


class PlanFile(_Strict):
    """A motion plan (nominal controls and trajectory with its beliefs) written by `simba plan` or `simba steer`."""

    format_version: Annotated[int, BeforeValidator(_version)] = Field(
        default=1,
        ge=1,
        le=FORMAT_VERSION,
        description=f"Plan format version; simba writes {FORMAT_VERSION}. A plan without it is format 1 (before the "
        "noise rules), read as the paper's rule with zero risk; format 2 has no per-step gates (each step has "
        "the file's gate).",
    )
    problem: str = Field(description="Name of the problem.")
    problem_sha256: str = Field(description="SHA-256 of the problem file's bytes.")
    formula: Annotated[str, BeforeValidator(_ltlf)] = Field(description="The LTLf formula planned for.")
    planner: Literal[PLAN_SOURCES] = Field(  # type: ignore[valid-type]  # pydantic reads the tuple as the literals
        description="The planner that found the plan, or steer for `simba steer`'s plan through waypoints."
    )
    seed: int = Field(description="Seed of the planner's random generator.")
    noise_rule: Literal[NOISE_RULES] = Field(  # type: ignore[valid-type]  # pydantic reads the tuple as the literals
        description="How the belief model picks R: gated (default) or paper (eq. (5))."
    )
    gate: float | None = Field(
        allow_inf_nan=False,
        description="The problem's gate: its measurement_noise.gate, else the default (1 - p_max) / 20 (unused by "
        "paper). Each step's own gate is in `steps`.",
    )
    options: dict[str, Any] = Field(description="The planner options used (PlannerOptions).")
    success: bool = Field(description="True iff the plan satisfies the formula (checked).")
    partial: bool = Field(default=False, description="True for a best partial branch that does not satisfy.")
    reason: str = Field(default="", description="`accepting`, or why no plan was found.")
    time_s: float = Field(ge=0, allow_inf_nan=False, description="Planning wall-clock time in seconds.")
    iterations: Count = Field(description="Planner iterations run.")
    restarts: Count = Field(
        default=0, description="Times the search started a new belief tree (planner.restart_after); 0 before them."
    )
    belief_tree_size: Count = Field(description="Vertices of the belief tree.")
    guide_tree_size: Count = Field(description="Vertices of the last guide tree.")
    guide_found: bool = Field(description="Whether a guide (SiMBA path or lead) was found.")
    task_plan: list[int] = Field(default_factory=list, description="Last task plan T.")
    execution: ExecutionRecord | None = Field(
        default=None, description="The execution judge's verdict where it ran (an overshooting closed loop), else null."
    )
    cost: CostRecord | None = Field(
        default=None, description="The found plan's cost, and its curve under --optimize; null without a plan."
    )
    mission: MissionRecord | None = Field(
        default=None,
        description="The certified bound on P(the executed trace satisfies the formula) of a found plan, else null.",
    )
    controls: Annotated[list[ControlSegment], BeforeValidator(_segments)] = Field(
        description="The nominal controls as segments held for `steps` steps."
    )
    steps: Annotated[list[PlanStep], BeforeValidator(_steps)] = Field(
        min_length=1, max_length=MAX_PLAN_STEPS + 1, description="One object per time step."
    )

    @model_validator(mode="before")
    @classmethod
    def _older_formats(cls, data: Any) -> Any:
        """A format-1 plan (before the noise rules) follows the paper's rule and has no risk; a format-2 plan (before
        the planned allocation) used the file's gate at every step."""
        if not isinstance(data, dict) or data.get("format_version", 1) not in (1, 2):
            return data
        steps = data.get("steps")
        if data.get("format_version", 1) == 1:
            if isinstance(steps, list):
                steps = [{**step, "risk": 0.0, "gate": None} if isinstance(step, dict) else step for step in steps]
            return {"noise_rule": "paper", "gate": None, **data, "steps": steps}
        gate = data.get("gate") if data.get("noise_rule") == "gated" else None
        if isinstance(steps, list):
            steps = [
                {**step, "gate": gate if k else None} if isinstance(step, dict) else step
                for k, step in enumerate(steps)
            ]
        return {**data, "steps": steps}


REQUIRED = tuple(name for name, field in PlanFile.model_fields.items() if field.is_required())
"""The fields every plan file has."""


def plan_file(doc: Any, *, file: str | None = None) -> PlanFile:
    """`doc` (a plan file's parsed JSON) validated with the model: SpecError naming the file, the field and what is
    wrong with it, an unknown key first (a typo usually explains a field missing beside it)."""
    if not isinstance(doc, dict):
        raise SpecError("a plan must be a JSON object", file=file)
    try:
        return PlanFile.model_validate(doc)
    except ValidationError as err:
        errors = err.errors(include_url=False)
        field, reason = _problem(next((e for e in errors if e["type"] == "extra_forbidden"), errors[0]))
        raise SpecError(reason, file=file, field=field) from None


_EXPECTED = {
    "bool_type": "true or false",
    "int_type": "a whole number",
    "float_type": "a finite number",
    "finite_number": "a finite number",
    "string_type": "text",
    "list_type": "a list",
    "dict_type": "an object",
    "model_type": "an object",
}
"""What a field of a pydantic type error's kind expects, as the message says it."""


def _problem(error: Mapping[str, Any]) -> tuple[str, str]:
    """(field path, one-line reason) of one pydantic error."""
    loc, kind, ctx = tuple(error["loc"]), error["type"], error.get("ctx", {})
    if kind == "missing":
        return field_path(loc[:-1]), f"missing field {loc[-1]!r}"
    if kind == "extra_forbidden":
        return field_path(loc), unknown_key(loc[-1], allowed_keys(loc[:-1], PlanFile))
    if kind == "value_error":
        return field_path(loc), error["msg"].removeprefix("Value error, ")
    expected = (
        _EXPECTED.get(kind)
        or ctx.get("expected")
        or ("ge" in ctx and f"at least {ctx['ge']:g}")
        or ("le" in ctx and f"at most {ctx['le']:g}")
    )
    if not expected:
        return field_path(loc), f"{error['msg']} (got {quoted(error['input'])})"
    return field_path(loc), f"expected {expected}, got {quoted(error['input'])}"


def plan_schema() -> dict:
    """The plan file's JSON Schema (draft 2020-12) with every field's description."""
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", **PlanFile.model_json_schema()}


def plan_schema_text() -> str:
    """The schema as the exact text committed under schemas/plan.schema.json."""
    return json.dumps(plan_schema(), indent=2) + "\n"
