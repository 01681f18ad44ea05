"""Plan files: JSON (the public interface users' scripts read, and what `simba check` and `simba plot` read
back) and CSV (one row a step, an export for spreadsheets and data frames), written atomically.

Field names are stable: problem, problem_sha256, formula, planner, seed, noise_rule, gate, options, success,
time_s, iterations, belief_tree_size, guide_tree_size, guide_found, execution (the execution judge's
{runs, refused, shortfalls}, or null), controls [{u_check, steps}], and steps
[{k, nominal_state, nominal_control, Sigma, Lambda, risk, gate, dfa_state, symbol, bounds}]; the model
`io.planfile.PlanFile` documents them (schemas/plan.schema.json is its schema), and every JSON plan written or
read is validated with it.
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from simba_cli.check.execution import shortfalls
from simba_cli.errors import FormulaError, SpecError
from simba_cli.io.files import atomic_write_text
from simba_cli.io.planfile import FORMAT_VERSION, REQUIRED, PlanFile, plan_file, segment_steps
from simba_cli.logic.pruning import problem_dfa
from simba_cli.problem.compiled import Atom, Problem
from simba_cli.problem.documents import MAX_DATA_BYTES, parse_json, read_text
from simba_cli.problem.model import MAX_PLAN_STEPS


def control_segments(controls: np.ndarray) -> list[tuple[np.ndarray, int]]:
    """Run-length encoding of per-step controls (N x m) into [(u_check, steps)], the plan file's `controls`."""
    segments: list[tuple[np.ndarray, int]] = []
    for u in np.asarray(controls, dtype=float):
        if segments and np.array_equal(segments[-1][0], u):
            segments[-1] = (segments[-1][0], segments[-1][1] + 1)
        else:
            segments.append((np.array(u), 1))
    return segments


def expand_controls(segments, m: int, limit: int = MAX_PLAN_STEPS) -> np.ndarray:
    """Per-step controls (N x m) from segments [(u_check, steps)] or [{u_check, steps}] (the inverse of
    `control_segments`); ValueError for a segment whose steps are not a whole number of at least one, or for
    segments that add up to more than `limit` steps (checked before anything is allocated)."""
    parsed = []
    for i, (seg, steps) in enumerate(zip(segments, segment_steps(segments, limit), strict=True)):
        u = seg["u_check"] if isinstance(seg, dict) else seg[0]
        try:
            parsed.append((np.asarray(u, dtype=float).reshape(m), steps))
        except (TypeError, ValueError):
            raise ValueError(f"segment {i}: u_check must be {m} numbers, got {u!r}"[:200]) from None
    rows = [np.broadcast_to(u, (steps, m)) for u, steps in parsed]
    return np.concatenate(rows) if rows else np.zeros((0, m))


def plan_document(result, problem) -> dict:
    """The plan as a JSON-ready dict, validated with the plan-file model (`io.planfile.PlanFile`) so that simba
    never writes a plan it would refuse to read; pydantic's ValidationError for a run without steps."""
    v = result.verification
    steps = []
    if v is not None:
        N = len(v.controls)
        for k in range(len(v.means)):
            steps.append(
                {
                    "k": k,
                    "nominal_state": v.means[k].tolist(),
                    "nominal_control": v.controls[k].tolist() if k < N else None,
                    "Sigma": v.Sigma[k].tolist(),
                    "Lambda": v.Lambda[k].tolist(),
                    "risk": float(v.risk[k]),
                    "gate": float(v.gates[k - 1]) if k and v.noise_rule == "gated" else None,
                    "dfa_state": int(v.dfa_states[k]) if k < len(v.dfa_states) else None,
                    "symbol": sorted(str(a) for a in v.symbols[k]),
                    "bounds": {
                        name: {"inside": float(v.p_in[k, j]), "outside": float(v.p_out[k, j])}
                        for j, name in enumerate(v.propositions)
                    },
                }
            )
    document = {
        "format_version": FORMAT_VERSION,
        "problem": problem.name,
        "problem_sha256": problem.sha256,
        "formula": result.formula,
        "planner": result.planner,
        "seed": result.seed,
        "noise_rule": problem.noise.rule,
        "gate": problem.noise.gate,
        "options": result.options.model_dump(mode="json"),
        "success": bool(result.success),
        "partial": bool(result.partial),
        "reason": result.reason,
        **result.stats.to_json(),
        "execution": _execution_record(result),
        "mission": _mission_record(result),
        "cost": result.cost.to_dict() if getattr(result, "cost", None) is not None else None,
        "controls": [
            {"u_check": u.tolist(), "steps": int(s)} for u, s in (control_segments(v.controls) if v is not None else [])
        ],
        "steps": steps,
    }
    PlanFile.model_validate(document)
    return document


def _mission_record(result) -> dict | None:
    """The plan's certified mission bound (`check.mission`) with the target it was planned for, or None."""
    bound = getattr(result, "mission", None)
    return None if bound is None else bound.to_dict(getattr(result, "mission_target", None))


def _execution_record(result) -> dict | None:
    """What the execution judge found for this plan (`check.execution`), or None where it did not run: its runs,
    whether it refused the plan, and the shortfalls' count."""
    report = getattr(result, "execution", None)
    if report is None:
        return None
    low = len(shortfalls(report))
    return {"runs": int(report.runs), "refused": bool(low), "shortfalls": low}


def run_summary(result) -> dict:
    """What `simba plan --json` prints: the run's outcome, sizes and times, and the failure report (null with a
    plan)."""
    v = result.verification
    return {
        "success": bool(result.success),
        "reason": result.reason,
        "stop": str(result.stop.value),
        "planner": result.planner,
        "formula": result.formula,
        "seed": result.seed,
        "noise_rule": result.noise_rule,
        **result.stats.to_json(),
        "steps": len(v.controls) if result.success else None,
        "risk": float(v.risk[-1]) if result.success else None,
        "mission": _mission_record(result),
        "cost": result.cost.to_dict() if result.cost is not None else None,
        "report": result.report.to_dict() if result.report is not None else None,
    }


def csv_columns(n: int, m: int, propositions) -> list[str]:
    """CSV header: k, x0.., u0.., sigma_ij.., lambda_ij.., q, symbol, p_in_<prop>.., p_out_<prop>.."""
    cols = ["k"] + [f"x{i}" for i in range(n)] + [f"u{i}" for i in range(m)]
    cols += [f"sigma_{i}{j}" for i in range(n) for j in range(n)]
    cols += [f"lambda_{i}{j}" for i in range(n) for j in range(n)]
    cols += ["risk", "q", "symbol"] + [f"p_in_{p}" for p in propositions] + [f"p_out_{p}" for p in propositions]
    return cols


def plan_csv(result, problem) -> str:
    """The plan's steps as CSV text; `symbol` is space-separated atoms, a missing control is empty."""
    doc = plan_document(result, problem)
    n = problem.system.n
    m = problem.system.m
    props = list(problem.propositions)
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(csv_columns(n, m, props))
    for st in doc["steps"]:
        u = st["nominal_control"] if st["nominal_control"] is not None else [""] * m
        writer.writerow(
            [
                st["k"],
                *map(repr, st["nominal_state"]),
                *(repr(x) if x != "" else "" for x in u),
                *(repr(x) for row in st["Sigma"] for x in row),
                *(repr(x) for row in st["Lambda"] for x in row),
                repr(st["risk"]),
                "" if st["dfa_state"] is None else st["dfa_state"],
                " ".join(st["symbol"]),
                *(repr(st["bounds"][p]["inside"]) for p in props),
                *(repr(st["bounds"][p]["outside"]) for p in props),
            ]
        )
    return out.getvalue()


def plan_text(result, problem, fmt: str = "json") -> str:
    """The plan file's text in `fmt` ("json" or "csv")."""
    if fmt == "json":
        return json.dumps(plan_document(result, problem), indent=1) + "\n"
    if fmt == "csv":
        return plan_csv(result, problem)
    raise SpecError(f"unknown plan format {fmt!r}: use json or csv")


def write_plan(result, problem, path: str | Path, fmt: str = "json") -> Path:
    """Write the plan to `path` atomically (temp file beside it, then os.replace)."""
    return atomic_write_text(path, plan_text(result, problem, fmt))


def read_plan(path: str | Path) -> dict:
    """Read a JSON plan file into the dict of `plan_document`'s fields. A CSV plan is an export without the
    problem's hash and the formula, so it cannot be checked: bad input, naming the JSON plan instead. Binary
    or garbled content, a file over MAX_DATA_BYTES, deep nesting and duplicate keys are bad input too."""
    path = Path(path)
    text, _ = read_text(path, what="plan", limit=MAX_DATA_BYTES)
    if text.lstrip().startswith("{"):
        doc = parse_json(text, str(path))
        if not isinstance(doc, dict):
            raise SpecError("a plan must be a JSON object", file=str(path))
        missing = [key for key in REQUIRED if key not in doc]
        if missing:
            raise SpecError(f"not a simba plan: missing {', '.join(missing)}", file=str(path))
        return doc
    if not text.strip():
        raise SpecError("the plan file is empty", file=str(path))
    if not text.lstrip().startswith("k,"):
        raise SpecError("not a simba plan: a plan is the JSON object simba plan -o PLAN.json writes", file=str(path))
    raise SpecError(
        "not a JSON plan; a CSV plan (--format csv) is an export of the steps without the problem's "
        "hash and the formula, so check or plot the JSON plan (simba plan -o PLAN.json)",
        file=str(path),
    )


@dataclass(frozen=True, eq=False)
class StoredPlan:
    """The arrays of a plan file, shape-checked against the problem.

    Steps k = 0..N: `means`, `Sigma`, `Lambda`, `risk` (N+1 rows), `step_controls` (N rows: each step's
    `nominal_control` but the last), `symbols`, `dfa_states`, and `p_in`, `p_out` (N+1, P) in
    `propositions` order; `nominal_controls` (N, m) is the expansion of the `controls` segments,
    `noise_rule` the rule the plan's beliefs follow, `gate` the problem's gate it records and `gates` (N,) each
    step's (the problem's where the file has none, as under the paper's rule), `success`
    whether the file says the plan satisfies its formula (false for a partial plan), and `execution_refused`
    whether `simba plan`'s execution judge refused it (its `execution` record); `first_path` (K, d) the first
    plan's nominal positions where an --optimize run recorded them."""

    formula: str
    success: bool
    noise_rule: str
    gate: float | None
    gates: np.ndarray
    nominal_controls: np.ndarray
    means: np.ndarray
    Sigma: np.ndarray
    Lambda: np.ndarray
    risk: np.ndarray
    step_controls: np.ndarray
    symbols: tuple[frozenset[Atom], ...]
    dfa_states: tuple[int | None, ...]
    p_in: np.ndarray
    p_out: np.ndarray
    propositions: tuple[str, ...]
    execution_refused: bool = False
    mission: float | None = None
    first_path: np.ndarray | None = None


def tree_document(result, problem: Problem) -> dict:
    """The `--tree` file of a run: its search trees (`PlanResult.export_trees`) and the problem file's hash."""
    return {**result.export_trees(), "problem": problem.name, "problem_sha256": problem.sha256}


def check_trees(trees, problem: Problem, file: str) -> dict:
    """A `--tree` document validated against `problem`: SpecError (naming the file) for the trees of another
    problem file, or vertices that do not have the problem's state dimension or parents that are not vertices."""
    if not isinstance(trees, dict) or not any(key in trees for key in ("belief_tree", "guide_tree", "guide_path")):
        raise SpecError("is not a tree file (the JSON object simba plan --tree writes)", file=file)
    sha = trees.get("problem_sha256")
    if sha is not None and problem.sha256 and sha != problem.sha256:
        raise SpecError(
            f"holds the trees of another problem file ({trees.get('problem')!r}, sha256 {str(sha)[:12]}); "
            f"this one is {problem.name!r}, sha256 {problem.sha256[:12]}",
            file=file,
        )
    for key in ("belief_tree", "guide_tree"):
        data = trees.get(key)
        if not data:
            continue
        try:
            mean = np.asarray(data["mean"], dtype=float)
            parent = np.asarray(data["parent"], dtype=int)
        except (KeyError, TypeError, ValueError):
            raise SpecError("needs 'mean' and 'parent' lists", file=file, field=key) from None
        if (
            mean.ndim != 2
            or mean.shape[1] != problem.system.n
            or parent.shape != (len(mean),)
            or (len(parent) and (parent.min() < -1 or parent.max() >= len(mean)))
        ):
            raise SpecError(
                f"is not a tree of this problem: its vertices must be {problem.system.n}-vector means "
                "with one parent each (-1 or a vertex)",
                file=file,
                field=key,
            )
    return trees


def load_plan(path: str | Path, problem: Problem) -> StoredPlan:
    """Read the plan file at `path` and validate it against `problem` (`read_plan`, then `stored_plan`)."""
    return stored_plan(problem, read_plan(path), file=str(path))


def stored_plan(problem: Problem, plan: dict, *, file: str | None = None) -> StoredPlan:
    """Validate a plan dict (as `read_plan` returns it) with the plan-file model, then against `problem`, and turn
    it into arrays.

    A plan made for another problem (its `problem_sha256` differs), a formula the problem cannot build, or fields
    of the wrong structure or shape are bad input: SpecError naming the field."""
    spec = plan_file(plan, file=file)
    if spec.problem_sha256 != problem.sha256:
        raise SpecError(
            f"the plan was made for problem {spec.problem!r} with sha256 {spec.problem_sha256[:12]}..., "
            f"not for {problem.path} ({problem.name!r}, sha256 {problem.sha256[:12]}...)",
            file=file,
            field="problem_sha256",
        )
    try:  # the check builds this automaton: a formula that does not parse or outgrows the limits is bad input
        problem_dfa(problem, spec.formula, field="formula")
    except FormulaError as err:  # the plan's formula: name the plan file, not the problem's
        raise FormulaError(err.reason, formula=err.formula, position=err.position, file=file, field="formula") from None
    n, m = problem.system.n, problem.system.m
    try:
        controls = expand_controls([(seg.u_check, seg.steps) for seg in spec.controls], m)
    except ValueError as exc:
        raise SpecError(str(exc), file=file, field="controls") from None
    names = tuple(problem.propositions)
    steps = spec.steps
    for k, step in enumerate(steps):
        where = f"steps[{k}]"
        if step.k != k:
            raise SpecError(f"expected k = {k}, got {step.k}", file=file, field=f"{where}.k")
        arrays: dict[str, tuple[list[float] | list[list[float]] | None, tuple[int, ...]]] = {
            "nominal_state": (step.nominal_state, (n,)),
            "Sigma": (step.Sigma, (n, n)),
            "Lambda": (step.Lambda, (n, n)),
        }
        if k < len(steps) - 1:
            arrays["nominal_control"] = (step.nominal_control, (m,))
        for key, (value, shape) in arrays.items():
            if value is None:
                raise SpecError(
                    f"expected {m} numbers (only the last step has no control), got null",
                    file=file,
                    field=f"{where}.{key}",
                )
            if np.shape(value) != shape:
                raise SpecError(
                    f"expected shape {list(shape)}, got {list(np.shape(value))}", file=file, field=f"{where}.{key}"
                )
        missing = [name for name in names if name not in step.bounds]
        if missing:
            raise SpecError(
                f"missing proposition {missing[0]!r} (the bounds name every proposition of the problem)",
                file=file,
                field=f"{where}.bounds",
            )
    first_path = None
    if spec.cost is not None and spec.cost.first_path is not None:
        first_path = np.array(spec.cost.first_path, dtype=float)
        if first_path.ndim != 2 or first_path.shape[1] != len(problem.system.position) or len(first_path) < 1:
            raise SpecError(
                f"expected rows of {len(problem.system.position)} position coordinates, got shape "
                f"{list(first_path.shape)}",
                file=file,
                field="cost.first_path",
            )
    return StoredPlan(
        formula=spec.formula,
        first_path=first_path,
        success=spec.success,
        noise_rule=spec.noise_rule,
        execution_refused=spec.execution is not None and spec.execution.refused,
        mission=spec.mission.probability if spec.mission is not None else None,
        gate=spec.gate,
        gates=np.array([problem.noise.gate if st.gate is None else st.gate for st in steps[1:]], dtype=float),
        nominal_controls=controls,
        means=np.array([st.nominal_state for st in steps], dtype=float),
        Sigma=np.array([st.Sigma for st in steps], dtype=float),
        Lambda=np.array([st.Lambda for st in steps], dtype=float),
        risk=np.array([st.risk for st in steps], dtype=float),
        step_controls=np.array([st.nominal_control for st in steps[:-1]], dtype=float).reshape(-1, m),
        symbols=tuple(frozenset(Atom.parse(text) for text in st.symbol) for st in steps),
        dfa_states=tuple(st.dfa_state for st in steps),
        p_in=np.array([[st.bounds[name].inside for name in names] for st in steps], dtype=float).reshape(
            -1, len(names)
        ),
        p_out=np.array([[st.bounds[name].outside for name in names] for st in steps], dtype=float).reshape(
            -1, len(names)
        ),
        propositions=names,
    )
