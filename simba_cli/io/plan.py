"""Plan files: JSON (the public interface users' scripts read, and what `simba check` and `simba plot` read
back) and CSV (one row a step, an export for spreadsheets and data frames), written atomically.

Field names are stable: problem, problem_sha256, formula, planner, seed, noise_rule, gate, options, success,
time_s, iterations, belief_tree_size, guide_tree_size, guide_found, execution (the execution judge's
{runs, refused, shortfalls}, or null), controls [{u_check, steps}], and steps
[{k, nominal_state, nominal_control, Sigma, Lambda, risk, dfa_state, symbol, bounds}]; `plan_schema`
documents them (schemas/plan.schema.json is its output). Format 1 (before noise rules) is read as the
paper's rule with zero risk.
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
from simba_cli.logic.pruning import problem_dfa
from simba_cli.planning import PLANNERS
from simba_cli.problem.compiled import NOISE_RULES, Atom, Problem
from simba_cli.problem.documents import MAX_DATA_BYTES, parse_json, read_text
from simba_cli.problem.loader import unknown_key
from simba_cli.problem.model import MAX_PLAN_STEPS

FORMAT_VERSION = 2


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
    parsed, total = [], 0
    for i, seg in enumerate(segments):
        u, steps = (seg["u_check"], seg["steps"]) if isinstance(seg, dict) else seg
        if isinstance(steps, (bool, np.bool_)) or not isinstance(steps, (int, np.integer)):
            raise ValueError(f"segment {i}: steps must be a whole number, got {steps!r}")
        if steps < 1:
            raise ValueError(f"segment {i} has {steps} steps; each segment needs at least one")
        total += int(steps)
        if total > limit:
            raise ValueError(f"the segments add up to more than {limit:,} steps (the limit of a plan)")
        try:
            parsed.append((np.asarray(u, dtype=float).reshape(m), int(steps)))
        except (TypeError, ValueError):
            raise ValueError(f"segment {i}: u_check must be {m} numbers, got {u!r}"[:200]) from None
    rows = [np.broadcast_to(u, (steps, m)) for u, steps in parsed]
    return np.concatenate(rows) if rows else np.zeros((0, m))


def plan_document(result, problem) -> dict:
    """The plan as a JSON-ready dict (see `plan_schema`); steps are empty when there is none to show."""
    v = result.verification
    steps = []
    if v is not None:
        N = len(v.controls)
        for k in range(len(v.means)):
            steps.append({
                "k": k,
                "nominal_state": v.means[k].tolist(),
                "nominal_control": v.controls[k].tolist() if k < N else None,
                "Sigma": v.Sigma[k].tolist(),
                "Lambda": v.Lambda[k].tolist(),
                "risk": float(v.risk[k]),
                "dfa_state": int(v.dfa_states[k]) if k < len(v.dfa_states) else None,
                "symbol": sorted(str(a) for a in v.symbols[k]),
                "bounds": {name: {"inside": float(v.p_in[k, j]), "outside": float(v.p_out[k, j])}
                           for j, name in enumerate(v.propositions)},
            })
    return {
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
        "time_s": float(result.time_s),
        "iterations": int(result.iterations),
        "belief_tree_size": int(result.belief_tree_size),
        "guide_tree_size": int(result.guide_tree_size),
        "guide_found": bool(result.guide_found),
        "task_plan": [int(q) for q in result.task_plan],
        "execution": _execution_record(result),
        "controls": [{"u_check": u.tolist(), "steps": int(s)}
                     for u, s in (control_segments(v.controls) if v is not None else [])],
        "steps": steps,
    }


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
    return {"success": bool(result.success), "reason": result.reason, "stop": str(result.stop.value),
            "planner": result.planner, "formula": result.formula, "seed": result.seed, "noise_rule": result.noise_rule,
            "time_s": float(result.time_s), "iterations": int(result.iterations),
            "belief_tree_size": int(result.belief_tree_size), "guide_tree_size": int(result.guide_tree_size),
            "guide_found": bool(result.guide_found), "task_plan": [int(q) for q in result.task_plan],
            "steps": len(v.controls) if result.success else None,
            "risk": float(v.risk[-1]) if result.success else None,
            "report": result.report.to_dict() if result.report is not None else None}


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
        writer.writerow([st["k"], *map(repr, st["nominal_state"]), *(repr(x) if x != "" else "" for x in u),
                         *(repr(x) for row in st["Sigma"] for x in row),
                         *(repr(x) for row in st["Lambda"] for x in row), repr(st["risk"]),
                         "" if st["dfa_state"] is None else st["dfa_state"], " ".join(st["symbol"]),
                         *(repr(st["bounds"][p]["inside"]) for p in props),
                         *(repr(st["bounds"][p]["outside"]) for p in props)])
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
        missing = [key for key in plan_schema()["required"] if key not in doc]
        if missing:
            raise SpecError(f"not a simba plan: missing {', '.join(missing)}", file=str(path))
        return doc
    if not text.strip():
        raise SpecError("the plan file is empty", file=str(path))
    if not text.lstrip().startswith("k,"):
        raise SpecError("not a simba plan: a plan is the JSON object simba plan -o PLAN.json writes", file=str(path))
    raise SpecError("not a JSON plan; a CSV plan (--format csv) is an export of the steps without the problem's "
                    "hash and the formula, so check or plot the JSON plan (simba plan -o PLAN.json)", file=str(path))


@dataclass(frozen=True, eq=False)
class StoredPlan:
    """The arrays of a plan file, shape-checked against the problem.

    Steps k = 0..N: `means`, `Sigma`, `Lambda`, `risk` (N+1 rows), `step_controls` (N rows: each step's
    `nominal_control` but the last), `symbols`, `dfa_states`, and `p_in`, `p_out` (N+1, P) in
    `propositions` order; `nominal_controls` (N, m) is the expansion of the `controls` segments,
    `noise_rule` the rule the plan's beliefs follow, `gate` the gated rule's level it records, `success`
    whether the file says the plan satisfies its formula (false for a partial plan), and `execution_refused`
    whether `simba plan`'s execution judge refused it (its `execution` record)."""

    formula: str
    success: bool
    noise_rule: str
    gate: float | None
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

    def __len__(self) -> int:
        return len(self.means)


def _array(value, shape: tuple[int, ...], where: str, file: str | None) -> np.ndarray:
    if isinstance(value, str) or not isinstance(value, list):
        raise SpecError(f"expected a list of numbers of shape {list(shape)}, got {_short(value)}", file=file,
                        field=where)
    try:
        out = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise SpecError(f"expected numbers of shape {list(shape)}, got {_short(value)}", file=file,
                        field=where) from exc
    if out.shape != shape:
        raise SpecError(f"expected shape {list(shape)}, got {list(out.shape)}", file=file, field=where)
    if not np.all(np.isfinite(out)):
        raise SpecError("entries must be finite numbers", file=file, field=where)
    return out


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _number(value, where: str, file: str | None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise SpecError(f"expected a finite number, got {_short(value)}", file=file, field=where)
    return float(value)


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
        raise SpecError(f"holds the trees of another problem file ({trees.get('problem')!r}, sha256 {str(sha)[:12]}); "
                        f"this one is {problem.name!r}, sha256 {problem.sha256[:12]}", file=file)
    for key in ("belief_tree", "guide_tree"):
        data = trees.get(key)
        if not data:
            continue
        try:
            mean = np.asarray(data["mean"], dtype=float)
            parent = np.asarray(data["parent"], dtype=int)
        except (KeyError, TypeError, ValueError):
            raise SpecError("needs 'mean' and 'parent' lists", file=file, field=key) from None
        if mean.ndim != 2 or mean.shape[1] != problem.system.n or parent.shape != (len(mean),) or (
                len(parent) and (parent.min() < -1 or parent.max() >= len(mean))):
            raise SpecError(f"is not a tree of this problem: its vertices must be {problem.system.n}-vector means "
                            "with one parent each (-1 or a vertex)", file=file, field=key)
    return trees


def load_plan(path: str | Path, problem: Problem) -> StoredPlan:
    """Read the plan file at `path` and validate it against `problem` (`read_plan`, then `stored_plan`)."""
    return stored_plan(problem, read_plan(path), file=str(path))


def stored_plan(problem: Problem, plan: dict, *, file: str | None = None) -> StoredPlan:
    """Validate a plan dict (as `read_plan` returns it) against `problem` and turn it into arrays.

    A plan made for another problem (its `problem_sha256` differs) or with fields of the wrong shape is
    bad input: SpecError naming the field."""
    if not isinstance(plan, dict):
        raise SpecError("a plan must be a JSON object", file=file)
    known = list(plan_schema()["properties"])
    for key in plan:
        if key not in known:
            raise SpecError(unknown_key(key, known), file=file, field=str(key))
    digest = plan.get("problem_sha256")
    if digest is None:
        raise SpecError("the plan has no problem_sha256 (a CSV plan holds only the steps: check the JSON plan)",
                        file=file, field="problem_sha256")
    if digest != problem.sha256:
        raise SpecError(f"the plan was made for problem {plan.get('problem')!r} with sha256 {str(digest)[:12]}..., "
                        f"not for {problem.path} ({problem.name!r}, sha256 {problem.sha256[:12]}...)",
                        file=file, field="problem_sha256")
    for key in ("formula", "success", "controls", "steps"):
        if key not in plan:
            raise SpecError("missing field", file=file, field=key)
    formula = plan["formula"]
    if not isinstance(formula, str):
        raise SpecError(f"expected the LTLf text, got {_short(formula)}", file=file, field="formula")
    try:   # the check builds this automaton: a formula that does not parse or outgrows the limits is bad input
        problem_dfa(problem, formula, field="formula")
    except FormulaError as err:   # the plan's formula: name the plan file, not the problem's
        raise FormulaError(err.reason, formula=err.formula, position=err.position, file=file,
                           field="formula") from None
    if not isinstance(plan["success"], bool):
        raise SpecError(f"expected true or false, got {_short(plan['success'])}", file=file, field="success")
    n, m = problem.system.n, problem.system.m
    segments = plan["controls"]
    if not isinstance(segments, list) or not all(isinstance(seg, dict) for seg in segments):
        raise SpecError("expected a list of {u_check, steps} segments", file=file, field="controls")
    try:
        controls = expand_controls(segments, m)
    except KeyError as exc:
        raise SpecError(f"a segment misses {exc.args[0]!r}", file=file, field="controls") from None
    except (TypeError, ValueError) as exc:
        raise SpecError(str(exc), file=file, field="controls") from None
    if not np.all(np.isfinite(controls)):
        raise SpecError("u_check entries must be finite numbers", file=file, field="controls")
    steps = plan["steps"]
    if not isinstance(steps, list) or not steps:
        raise SpecError("expected a non-empty list of steps", file=file, field="steps")
    if len(steps) > MAX_PLAN_STEPS + 1:
        raise SpecError(f"the plan has {len(steps):,} steps; the limit is {MAX_PLAN_STEPS + 1:,} (k = 0 .. "
                        f"{MAX_PLAN_STEPS:,})", file=file, field="steps")
    names = tuple(problem.propositions)
    version = plan.get("format_version", 1)
    if isinstance(version, bool) or version not in range(1, FORMAT_VERSION + 1):
        raise SpecError(f"this simba reads plan format versions 1 to {FORMAT_VERSION}, got {_short(version)}",
                        file=file, field="format_version")
    rule = plan.get("noise_rule", "paper" if version == 1 else None)
    gate = plan.get("gate")
    if gate is not None and (isinstance(gate, bool) or not isinstance(gate, int | float)):
        raise SpecError(f"expected a number, got {_short(gate)}", file=file, field="gate")
    if rule not in NOISE_RULES:
        raise SpecError(f"expected one of {', '.join(NOISE_RULES)}, got {rule!r}", file=file, field="noise_rule")
    means, Sigma, Lambda, risk, step_controls, labels, states, p_in, p_out = [], [], [], [], [], [], [], [], []
    for k, entry in enumerate(steps):
        where = f"steps[{k}]"
        if not isinstance(entry, dict):
            raise SpecError("expected an object", file=file, field=where)
        try:
            if entry["k"] != k:
                raise SpecError(f"expected k = {k}, got {entry['k']!r}", file=file, field=f"{where}.k")
            means.append(_array(entry["nominal_state"], (n,), f"{where}.nominal_state", file))
            Sigma.append(_array(entry["Sigma"], (n, n), f"{where}.Sigma", file))
            Lambda.append(_array(entry["Lambda"], (n, n), f"{where}.Lambda", file))
            risk.append(_number(entry["risk"], f"{where}.risk", file) if version > 1 else 0.0)
            if k < len(steps) - 1:
                step_controls.append(_array(entry["nominal_control"], (m,), f"{where}.nominal_control", file))
            if not isinstance(entry["symbol"], list) or not all(isinstance(t, str) for t in entry["symbol"]):
                raise SpecError("expected a list of atoms such as [\"a\", \"!b\"]", file=file,
                                field=f"{where}.symbol")
            labels.append(frozenset(Atom.parse(text) for text in entry["symbol"]))
            state = entry["dfa_state"]
            if state is not None and (isinstance(state, bool) or not isinstance(state, int)):
                raise SpecError(f"expected a whole number or null, got {_short(state)}", file=file,
                                field=f"{where}.dfa_state")
            states.append(state)
            stored = entry["bounds"]
            if not isinstance(stored, dict):
                raise SpecError("expected {proposition: {inside, outside}}", file=file, field=f"{where}.bounds")
            p_in.append([_number(stored[name]["inside"], f"{where}.bounds.{name}.inside", file) for name in names])
            p_out.append([_number(stored[name]["outside"], f"{where}.bounds.{name}.outside", file)
                          for name in names])
        except KeyError as exc:
            raise SpecError(f"missing field {exc.args[0]!r}", file=file, field=where) from exc
        except (TypeError, ValueError) as exc:
            raise SpecError(f"malformed step: {exc}", file=file, field=where) from exc
    execution = plan.get("execution")
    if execution is not None and (not isinstance(execution, dict) or not isinstance(execution.get("refused"), bool)):
        raise SpecError(f"expected null or {{runs, refused, shortfalls}}, got {_short(execution)}", file=file,
                        field="execution")
    return StoredPlan(formula=str(plan["formula"]), success=bool(plan["success"]), noise_rule=rule,
                      execution_refused=execution is not None and execution["refused"],
                      gate=None if gate is None else float(gate),
                      nominal_controls=controls, means=np.array(means), Sigma=np.array(Sigma),
                      Lambda=np.array(Lambda), risk=np.array(risk),
                      step_controls=np.array(step_controls).reshape(-1, m),
                      symbols=tuple(labels), dfa_states=tuple(states), p_in=np.array(p_in).reshape(-1, len(names)),
                      p_out=np.array(p_out).reshape(-1, len(names)), propositions=names)



def _matrix(description: str) -> dict:
    return {"description": description, "type": "array", "items": {"type": "array", "items": {"type": "number"}}}


def plan_schema() -> dict:
    """JSON Schema (draft 2020-12) of the JSON plan file; schemas/plan.schema.json is this, verbatim."""
    vector = {"type": "array", "items": {"type": "number"}}
    step = {
        "type": "object",
        "description": "The belief after step k (k = 0 is the initial belief).",
        "required": ["k", "nominal_state", "nominal_control", "Sigma", "Lambda", "risk", "dfa_state", "symbol",
                     "bounds"],
        "properties": {
            "k": {"type": "integer", "minimum": 0, "description": "Time step."},
            "nominal_state": {**vector, "description": "Nominal mean x_check_k (n)."},
            "nominal_control": {"description": "Control u_check_k applied from step k to k+1; null on the last step.",
                                "anyOf": [vector, {"type": "null"}]},
            "Sigma": _matrix("Estimation-error covariance Sigma_k (n x n)."),
            "Lambda": _matrix("Covariance Lambda_k of the state estimate around the nominal (n x n)."),
            "risk": {"type": "number", "minimum": 0, "description": "Upper bound on the chance that the executed "
                     "closed loop has left the belief model by this step's measurement (gated noise rule); the "
                     "next step's bounds subtract it. 0 under the paper's rule."},
            "dfa_state": {"description": "DFA state after reading this step's symbol (null past a failure).",
                          "anyOf": [{"type": "integer"}, {"type": "null"}]},
            "symbol": {"type": "array", "items": {"type": "string"},
                       "description": "Atoms that hold: `a` (inside with its probability) or `!a` (outside)."},
            "bounds": {"type": "object", "description": "Per proposition: lower bounds on P(inside), P(outside) "
                                                        "for the executed closed loop (docs/noise-rules.md).",
                       "additionalProperties": {
                           "type": "object", "required": ["inside", "outside"],
                           "properties": {"inside": {"type": "number", "minimum": 0, "maximum": 1},
                                          "outside": {"type": "number", "minimum": 0, "maximum": 1}}}},
        },
        "additionalProperties": False,
    }
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "simba plan",
        "description": "A motion plan (nominal controls and trajectory with its beliefs) written by `simba plan`.",
        "type": "object",
        "required": ["problem", "problem_sha256", "formula", "planner", "seed", "noise_rule", "gate", "options",
                     "success", "time_s",
                     "iterations", "belief_tree_size", "guide_tree_size", "guide_found", "controls", "steps"],
        "properties": {
            "format_version": {"type": "integer", "const": FORMAT_VERSION, "description": "Plan format version."},
            "problem": {"type": "string", "description": "Name of the problem."},
            "problem_sha256": {"type": "string", "description": "SHA-256 of the problem file's bytes."},
            "formula": {"type": "string", "description": "The LTLf formula planned for."},
            "planner": {"type": "string", "enum": list(PLANNERS)},
            "seed": {"type": "integer", "description": "Seed of the planner's random generator."},
            "noise_rule": {"type": "string", "enum": list(NOISE_RULES),
                           "description": "How the belief model picks R: gated (default) or paper (eq. (5))."},
            "gate": {"type": "number", "description": "The gated rule's per-step level (unused by paper)."},
            "options": {"type": "object", "description": "The planner options used (PlannerOptions)."},
            "success": {"type": "boolean", "description": "True iff the plan satisfies the formula (checked)."},
            "partial": {"type": "boolean", "description": "True for a best partial branch that does not satisfy."},
            "reason": {"type": "string", "description": "`accepting`, or why no plan was found."},
            "time_s": {"type": "number", "minimum": 0, "description": "Planning wall-clock time in seconds."},
            "iterations": {"type": "integer", "minimum": 0, "description": "Planner iterations run."},
            "belief_tree_size": {"type": "integer", "minimum": 0, "description": "Vertices of the belief tree."},
            "guide_tree_size": {"type": "integer", "minimum": 0, "description": "Vertices of the last guide tree."},
            "guide_found": {"type": "boolean", "description": "Whether a guide (SiMBA path or lead) was found."},
            "task_plan": {"type": "array", "items": {"type": "integer"}, "description": "Last task plan T."},
            "execution": {"type": ["object", "null"], "additionalProperties": False,
                          "description": "The execution judge's verdict where it ran (an overshooting closed loop), "
                                         "else null.",
                          "properties": {"runs": {"type": "integer", "minimum": 1},
                                         "refused": {"type": "boolean"},
                                         "shortfalls": {"type": "integer", "minimum": 0}}},
            "controls": {"type": "array", "description": "The nominal controls as segments held for `steps` steps.",
                         "items": {"type": "object", "required": ["u_check", "steps"], "additionalProperties": False,
                                   "properties": {"u_check": vector, "steps": {"type": "integer", "minimum": 1}}}},
            "steps": {"type": "array", "items": step, "description": "One object per time step."},
        },
        "additionalProperties": False,
    }


def plan_schema_text() -> str:
    """The schema as the exact text committed under schemas/plan.schema.json."""
    return json.dumps(plan_schema(), indent=2) + "\n"
