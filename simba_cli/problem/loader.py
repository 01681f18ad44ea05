"""Load a problem file (YAML or JSON): parse, validate with the pydantic model, compile to a `Problem`.

Every failure raises `SpecError` naming the file, the field path and what is wrong. Formulas stay text here: their
syntax and the propositions they name are checked by the logic layer (`logic.check_formulas`; every command reads
a problem with `logic.read_problem`, which does both).
"""

from __future__ import annotations

import difflib
import hashlib
import math
import re
from dataclasses import replace
from pathlib import Path
from typing import Any, NoReturn, cast

import numpy as np
from pydantic import BaseModel, ValidationError

from simba_cli.errors import SpecError
from simba_cli.problem import documents
from simba_cli.problem.compiled import (
    EXECUTION_RUNS,
    GATE_SHARE,
    InitialBelief,
    NoiseMap,
    Problem,
    Proposition,
    Region,
    System,
)
from simba_cli.problem.model import MAX_DIMENSION, PlannerOptions, ProblemFile, planner_budget_problems
from simba_cli.problem.shapes import ShapeError, compile_shape
from simba_cli.system import discretize, lqr_gain, spectral_radius

_NAME = re.compile(r"[a-z_][a-z0-9_]*\Z")


def read_document(path: str | Path) -> tuple[Any, bytes]:
    """The parsed YAML/JSON document of `path` and its raw bytes; syntax errors give line and column, and the
    limits of `documents` (size, nesting, duplicate keys, alias expansion) apply."""
    doc, raw = documents.read_document(path)
    if not isinstance(doc, dict):
        got = (
            "nothing (only comments or blank lines)"
            if doc is None
            else "a list"
            if isinstance(doc, list)
            else f"a single value ({quoted(doc)})"
            if isinstance(doc, str | int | float)
            else type(doc).__name__
        )
        raise SpecError(f"the top level must be a mapping of keys (name, system, ...), got {got}", file=str(path))
    return doc, raw


def load_problem(path: str | Path) -> Problem:
    """Read, validate and compile the problem file at `path`."""
    doc, raw = read_document(path)
    file = str(path)
    _check_magnitudes(doc, file)
    try:
        spec = ProblemFile.model_validate(doc)
    except ValidationError as err:
        raise SpecError("invalid problem file", file=file, problems=_pydantic_problems(err)) from None
    return build_problem(spec, file, hashlib.sha256(raw).hexdigest())


def planner_options(problem: Problem, update: dict[str, Any], source: str) -> PlannerOptions:
    """The problem's planner options with the fields in `update` replaced (values as given, e.g. text from the
    command line), validated by the model and against the limits that depend on the problem
    (`planner_budget_problems`); SpecError naming each bad field as `source NAME` (e.g. `--set max_steps`)."""
    try:
        options = PlannerOptions.model_validate({**problem.planner.model_dump(), **update})
    except ValidationError as err:
        raise SpecError(
            "invalid planner option",
            field=source,
            problems=[
                (f"{source} {field}".rstrip(), message)  # a check of the whole model names no field
                for field, message in _pydantic_problems(err, PlannerOptions)
            ],
        ) from None
    budget = planner_budget_problems(options, problem.system.n, problem.dim)
    if budget:
        raise SpecError(
            "invalid planner option",
            field=source,
            problems=[(f"{source} {option}", message) for option, message in budget],
        )
    return options


MAX_MAGNITUDE = 1e15
"""Finite numbers in a problem file are at most 1e15 in magnitude (products of a few of them must stay finite in
the belief recursion; infinity is allowed where a field gives it a meaning, such as an unbounded state)."""


def _check_magnitudes(doc: Any, file: str) -> None:
    """SpecError naming the field of the first finite number beyond MAX_MAGNITUDE (iteratively, any depth)."""
    stack: list[tuple[Any, tuple]] = [(doc, ())]
    while stack:
        value, loc = stack.pop()
        if isinstance(value, dict):
            stack.extend((v, loc + (k,)) for k, v in value.items())
        elif isinstance(value, list):
            stack.extend((v, loc + (i,)) for i, v in enumerate(value))
        elif isinstance(value, int | float) and not isinstance(value, bool):
            # an int is compared as an int: a long one does not convert to float
            if (isinstance(value, int) or math.isfinite(value)) and abs(value) > MAX_MAGNITUDE:
                digits = len(str(abs(value))) if isinstance(value, int) else 0
                shown = f"an integer of {digits} digits" if digits >= 300 else f"{value:g}"
                raise SpecError(
                    f"{shown} is out of range: finite numbers are at most {MAX_MAGNITUDE:g} in magnitude",
                    file=file,
                    field=field_path(loc),
                )


def _pydantic_problems(err: ValidationError, model: type[BaseModel] = ProblemFile) -> list[tuple[str, str]]:
    """(field path, message) per error of validating `model`, in the file's terms: an unknown key with the closest
    allowed one, a missing field, a bad value quoted."""
    problems = []
    for e in err.errors(include_url=False):
        loc = tuple(e["loc"])
        # Errors raised inside our own validators (matrix shorthand, one-of checks) are prefixed by pydantic.
        msg = e["msg"].removeprefix("Value error, ")
        if e["type"] == "extra_forbidden":
            key = loc[-1]
            msg = unknown_key(key, allowed_keys(loc[:-1], model))
            loc = loc[:-1] + (key,)
        elif e["type"] == "missing":
            msg = "required field is missing"
        elif e["type"] in ("too_short", "too_long") and loc in (("workspace", "bounds"), ("system", "position")):
            msg = (
                f"needs 2 or 3 entries, one per workspace dimension (simba plans in 2D and 3D workspaces "
                f"only), got {len(e['input'])}"
            )
        elif e["type"] not in ("value_error", "assertion_error") and isinstance(e.get("input"), str | int | float):
            # pydantic's own checks (ranges, types: "Input should be a valid boolean") do not echo the value
            msg = f"{msg} (got {quoted(e['input'])})"
        problems.append((e["type"] != "extra_forbidden", field_path(loc), msg))
    # An unknown key usually explains a "missing" one next to it (a typo), so it comes first.
    return [(field, msg) for _, field, msg in sorted(problems, key=lambda p: p[0])]


def quoted(value: Any) -> str:
    """A bad value as a message quotes it: its repr, cut to 60 characters (in problem and plan files alike)."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def allowed_keys(loc: tuple, root: type[BaseModel]) -> list[str]:
    """The field names of the model at `loc` in `root`, for suggesting the closest key to an unknown one.

    Dict keys (regions.NAME) and list indices (union[i]) stay at the container's item model."""
    model = root
    for part in loc:
        if isinstance(part, str) and part in model.model_fields:
            inner = _field_model(model.model_fields[part].annotation)
            if inner is None:
                return []
            model = inner
    return sorted(model.model_fields)


def _field_model(annotation: Any) -> type[BaseModel] | None:
    """The pydantic model inside an annotation such as `X | None`, `list[X]` or `dict[str, X]`."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in getattr(annotation, "__args__", ()):
        found = _field_model(arg)
        if found is not None:
            return found
    return None


def field_path(loc: tuple) -> str:
    """A pydantic error location as a field path: `system.B`, `regions.goal.union[1]`."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


class _Builder:
    """Compiles a validated `ProblemFile` into arrays, raising SpecError at the first cross-field problem."""

    def __init__(self, spec: ProblemFile, file: str):
        self.spec = spec
        self.file = file

    def fail(self, field: str, message: str) -> NoReturn:
        raise SpecError(message, file=self.file, field=field)

    def matrix(self, field: str, value: list[list[float]], shape: tuple[int, int], names: str) -> np.ndarray:
        arr = np.asarray(value, dtype=float)
        if arr.shape != shape:
            self.fail(field, f"expected {shape[0]}x{shape[1]} ({names}), got {arr.shape[0]}x{arr.shape[1]}")
        if not np.all(np.isfinite(arr)):
            self.fail(field, "entries must be finite numbers")
        return arr

    def covariance(self, field: str, value, n: int, names: str, definite: bool) -> np.ndarray:
        arr = self.matrix(field, value, (n, n), names)
        scale = max(1.0, float(np.max(np.abs(arr))))
        if not np.allclose(arr, arr.T, rtol=0, atol=1e-9 * scale):
            i, j = np.unravel_index(np.argmax(np.abs(arr - arr.T)), arr.shape)
            self.fail(
                field,
                f"must be symmetric, but entry [{i}][{j}] = {arr[i, j]:g} differs from [{j}][{i}] = {arr[j, i]:g}",
            )
        arr = 0.5 * (arr + arr.T)
        problem = definiteness_problem(arr, definite)
        if problem:
            self.fail(field, f"must be positive {'definite' if definite else 'semi-definite'}, but {problem}")
        return arr

    def build(self, sha256: str) -> Problem:
        s = self.spec
        workspace = np.asarray(s.workspace.bounds, dtype=float)
        for i, (lo, hi) in enumerate(workspace):
            if not (np.isfinite(lo) and np.isfinite(hi)):
                self.fail(f"workspace.bounds[{i}]", f"must be finite (the workspace is bounded), got [{lo:g}, {hi:g}]")
            if not lo < hi:
                self.fail(f"workspace.bounds[{i}]", f"low {lo:g} must be below high {hi:g}")
        d = workspace.shape[0]
        system, notes = self.system(workspace)
        regions = self.regions(workspace)
        propositions = self.propositions(regions)
        noise = self.noise(system.p, regions)
        initial = self.initial(system, workspace)
        formulas = self.formulas()
        for name, region in regions.items():
            if region.dim != d:
                self.fail(f"regions.{name}", f"has {region.dim} dimensions, the workspace {d}")
        for option, message in planner_budget_problems(s.planner, system.n, d):
            self.fail(f"planner.{option}", message)
        notes += _shadowed_noise_regions(noise, regions)
        if s.measurement_noise.rule == "paper" and s.measurement_noise.gate is not None:
            notes.append(
                "measurement_noise.gate is unused under the paper noise rule (it sets the gated rule's "
                "level); simba plan --noise-rule gated uses it"
            )
        problem = Problem(
            name=s.name,
            description=s.description,
            path=self.file,
            sha256=sha256,
            workspace=workspace,
            system=system,
            regions=regions,
            propositions=propositions,
            noise=noise,
            initial=initial,
            formulas=formulas,
            default_formula=s.default_formula,
            mission_probability=s.mission_probability,
            planner=s.planner,
            notes=tuple(notes),
        )
        if problem.needs_execution_check:
            note = (
                f"the closed loop A - BK overshoots: a position offset comes back {system.fix_overshoot:.2f} times "
                "its size on the far side of the nominal, so a fix the plan did not count on can push runs across "
                f"it (chance about {problem.overshoot_risk:.2g} per crossing, above the gate {noise.gate:g}); simba "
                f"plan runs every found plan {EXECUTION_RUNS:,} times with the realistic filter before returning it, "
                "and a better damped controller avoids this"
            )
            problem = replace(problem, notes=problem.notes + (note,))
        return problem

    def system(self, workspace: np.ndarray) -> tuple[System, list[str]]:
        sys_ = self.spec.system
        n, m, p = len(sys_.A), len(sys_.control_bounds), len(sys_.C)
        for field, size, what in (
            ("system.A", n, "the state dimension n"),
            ("system.control_bounds", m, "the control dimension m"),
            ("system.C", p, "the measurement dimension p"),
        ):
            if size > MAX_DIMENSION:
                self.fail(field, f"{what} is {size}; the limit is {MAX_DIMENSION}")
        A = self.matrix("system.A", sys_.A, (n, n), "n x n")
        B = self.matrix("system.B", sys_.B, (n, m), "n x m")
        C = self.matrix("system.C", sys_.C, (p, n), "p x n")
        D = np.zeros((p, m)) if sys_.D is None else self.matrix("system.D", sys_.D, (p, m), "p x m")
        Q = self.covariance("system.Q", sys_.Q, n, "n x n", definite=False)
        notes = []
        if sys_.continuous:
            with np.errstate(all="ignore"):
                A, B, Q = discretize(A, B, Q, sys_.dt)
            if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B)) and np.all(np.isfinite(Q))):
                self.fail(
                    "system.dt",
                    f"discretizing the continuous-time system at dt = {sys_.dt:g} s overflows "
                    "(the matrices are not finite): choose a smaller dt",
                )
            notes.append(f"continuous-time A, B, Q discretized with a zero-order hold at dt = {sys_.dt:g} s")
        d = workspace.shape[0]
        position = tuple(sys_.position)
        if len(position) != d:
            self.fail(
                "system.position", f"expected {d} state indices (one per workspace dimension), got {len(position)}"
            )
        if len(set(position)) != d or not all(0 <= i < n for i in position):
            self.fail("system.position", f"indices must be distinct and within 0..{n - 1}, got {list(position)}")
        state_bounds = self.state_bounds(n, position, workspace)
        control_bounds = np.asarray(sys_.control_bounds, dtype=float)
        for i, (lo, hi) in enumerate(control_bounds):
            if not lo <= hi:
                self.fail(f"system.control_bounds[{i}]", f"low {lo:g} must not exceed high {hi:g}")
        K, source = self.gain(A, B, n, m)
        radius = spectral_radius(A - B @ K)
        if radius >= 1.0:
            self.fail(
                "controller", f"the closed loop A - BK is not stable: its spectral radius is {radius:.4g} (must be < 1)"
            )
        return System(
            A=A,
            B=B,
            C=C,
            D=D,
            Q=Q,
            K=K,
            dt=float(sys_.dt),
            position=position,
            state_bounds=state_bounds,
            control_bounds=control_bounds,
            discretized=sys_.continuous,
            gain_source=source,
        ), notes

    def state_bounds(self, n: int, position: tuple[int, ...], workspace: np.ndarray) -> np.ndarray:
        given = self.spec.system.state_bounds
        if given is not None and len(given) != n:
            self.fail("system.state_bounds", f"expected {n} entries (n), got {len(given)}")
        bounds = np.tile([-np.inf, np.inf], (n, 1))
        for axis, i in enumerate(position):
            bounds[i] = workspace[axis]
        for i, pair in enumerate(given or []):
            if pair is None:
                continue
            lo, hi = pair
            if not lo < hi:
                self.fail(f"system.state_bounds[{i}]", f"low {lo:g} must be below high {hi:g}")
            bounds[i] = (lo, hi)
        return bounds

    def gain(self, A: np.ndarray, B: np.ndarray, n: int, m: int) -> tuple[np.ndarray, str]:
        ctrl = self.spec.controller
        if ctrl.K is not None:
            return self.matrix("controller.K", ctrl.K, (m, n), "m x n"), "K"
        assert ctrl.lqr is not None, "the controller has exactly one of K or lqr (validated)"
        Qw = self.covariance("controller.lqr.Q", ctrl.lqr.Q, n, "n x n", definite=False)
        Rw = self.covariance("controller.lqr.R", ctrl.lqr.R, m, "m x m", definite=True)
        try:
            return lqr_gain(A, B, Qw, Rw), "lqr"
        except (np.linalg.LinAlgError, ValueError) as err:
            self.fail("controller.lqr", f"the discrete Riccati equation has no stabilizing solution ({err})")

    def regions(self, workspace: np.ndarray) -> dict[str, Region]:
        out = {}
        if not self.spec.regions:
            self.fail("regions", "at least one region is needed")
        # The sensor's map covers wherever the true state can be, so a region only the noise map uses may reach
        # past the workspace (a good-measurement region whose face is the workspace's edge would otherwise
        # charge the gated rule's risk at every step a belief spends near that edge).
        noise_only = {entry.region for entry in self.spec.measurement_noise.regions} - {
            prop.region for prop in self.spec.propositions.values()
        }
        for name, shape in self.spec.regions.items():
            if not _NAME.match(name):
                self.fail(f"regions.{name}", "region names are lower-case identifiers ([a-z_][a-z0-9_]*)")
            try:
                pieces, kind = compile_shape(shape, workspace, inside=name not in noise_only)
            except ShapeError as err:
                self.fail(f"regions.{name}" + (f".{err.where}" if err.where else ""), str(err))
            out[name] = Region(name=name, pieces=pieces, kind=kind)
        return out

    def propositions(self, regions: dict[str, Region]) -> dict[str, Proposition]:
        out = {}
        for name, prop in self.spec.propositions.items():
            if not _NAME.match(name):
                self.fail(f"propositions.{name}", "proposition names are lower-case identifiers ([a-z_][a-z0-9_]*)")
            elif name in ("true", "false"):
                self.fail(f"propositions.{name}", f"{name!r} is a constant of the formula language, not a name")
            if prop.region not in regions:
                self.fail(f"propositions.{name}.region", _unknown("region", prop.region, regions))
            out[name] = Proposition(name=name, region=prop.region, probability=prop.probability)
        return out

    def noise(self, p: int, regions: dict[str, Region]) -> NoiseMap:
        mn = self.spec.measurement_noise
        default = self.covariance("measurement_noise.default", mn.default, p, "p x p", definite=True)
        entries = []
        for i, entry in enumerate(mn.regions):
            if entry.region not in regions:
                self.fail(f"measurement_noise.regions[{i}].region", _unknown("region", entry.region, regions))
            R = self.covariance(f"measurement_noise.regions[{i}].R", entry.R, p, "p x p", definite=True)
            entries.append((entry.region, R))
        slack = self.slack()
        gate, budget = (slack / GATE_SHARE, slack) if mn.gate is None else (float(mn.gate), None)
        return NoiseMap(default=default, entries=tuple(entries), rule=mn.rule, gate=gate, budget=budget)

    def slack(self) -> float:
        """The tightest threshold's slack 1 - p_max: the default gate's measure and the planned allocation's budget."""
        tightest = max((p.probability for p in self.spec.propositions.values()), default=0.95)
        return 1.0 - tightest

    def initial(self, system: System, workspace: np.ndarray) -> InitialBelief:
        ib = self.spec.initial_belief
        n = system.n
        mean = np.asarray(ib.mean, dtype=float)
        if mean.shape != (n,):
            self.fail("initial_belief.mean", f"expected {n} entries (n), got {mean.size}")
        for i, x in enumerate(mean):
            if not np.isfinite(x):
                self.fail(f"initial_belief.mean[{i}]", f"must be a finite number, got {x:g}")
        for axis, i in enumerate(system.position):
            lo, hi = workspace[axis]
            if not lo <= mean[i] <= hi:
                self.fail(
                    f"initial_belief.mean[{i}]",
                    f"{mean[i]:g} lies outside workspace.bounds[{axis}] "
                    f"[{lo:g}, {hi:g}]: the start must lie in the workspace",
                )
        for i, (lo, hi) in enumerate(system.state_bounds):
            if not lo <= mean[i] <= hi:
                self.fail(
                    f"initial_belief.mean[{i}]",
                    f"{mean[i]:g} lies outside system.state_bounds[{i}] "
                    f"[{lo:g}, {hi:g}]: the start must lie within the state bounds",
                )
        cov = self.covariance("initial_belief.covariance", ib.covariance, n, "n x n", definite=False)
        est = (
            np.zeros((n, n))
            if ib.estimate_covariance is None
            else self.covariance(
                "initial_belief.estimate_covariance", ib.estimate_covariance, n, "n x n", definite=False
            )
        )
        return InitialBelief(mean=mean, covariance=cov, estimate_covariance=est)

    def formulas(self) -> dict[str, str]:
        """The formulas as text, with the default among them (what they say is `logic.check_formulas`'s to check)."""
        default = self.spec.default_formula
        if default is not None and default not in self.spec.formulas:
            self.fail("default_formula", _unknown("formula", default, self.spec.formulas))
        return dict(self.spec.formulas)


def definiteness_problem(arr: np.ndarray, definite: bool) -> str | None:
    """What keeps the symmetric matrix `arr` from being positive definite (or semi-definite), None if nothing.

    The test is scale-free: the matrix is scaled to unit diagonal (D^-1/2 arr D^-1/2, a congruence, so
    definiteness is unchanged) before its eigenvalues are compared with a tolerance, so diag(1e10, 0.01) is as
    definite as the identity. A zero diagonal entry is allowed in a semi-definite matrix when its row is zero."""
    diag = np.diag(arr).copy()
    for i in range(len(diag)):
        if diag[i] < 0:
            return (
                f"it has the negative eigenvalue {float(np.min(np.linalg.eigvalsh(arr))):g} (its diagonal entry "
                f"[{i}][{i}] is {diag[i]:g})"
            )
    scale = max(float(np.max(np.abs(arr))), np.finfo(float).tiny)
    zero = diag == 0.0
    if definite and np.any(zero):
        i = int(np.flatnonzero(zero)[0])
        return f"its diagonal entry [{i}][{i}] is 0 (every variance must be positive)"
    for i in np.flatnonzero(zero).tolist():
        j = int(np.argmax(np.abs(arr[i])))
        if abs(arr[i, j]) > 1e-12 * scale:
            return (
                f"it has the negative eigenvalue {float(np.min(np.linalg.eigvalsh(arr))):g} (entry [{i}][{i}] "
                f"is 0 but [{i}][{j}] is {arr[i, j]:g})"
            )
    keep = np.flatnonzero(~zero)
    if not len(keep):
        return None
    root = np.sqrt(diag[keep])
    unit = arr[np.ix_(keep, keep)] / np.outer(root, root)
    low = float(np.min(np.linalg.eigvalsh(unit)))
    if definite and low <= 1e-12:
        return (
            f"it is singular or indefinite (smallest eigenvalue {float(np.min(np.linalg.eigvalsh(arr))):g}, "
            f"{low:.3g} after scaling to unit diagonal)"
        )
    if not definite and low < -1e-9:
        return f"it has the negative eigenvalue {float(np.min(np.linalg.eigvalsh(arr))):g}"
    return None


def _shadowed_noise_regions(noise: NoiseMap, regions: dict[str, Region]) -> list[str]:
    """Notes for listed noise regions whose every piece lies inside one piece of the regions listed before them:
    the first listed region containing a point wins, so their R never applies."""
    notes = []
    for i, (name, _) in enumerate(noise.entries):
        earlier = [(other, piece) for other, _ in noise.entries[:i] for piece in regions[other].pieces]
        covering = [
            next((other for other, q in earlier if q.contains(piece.vertices, tol=1e-9).all()), None)
            for piece in regions[name].pieces
        ]
        if None not in covering:
            listed = ", ".join(dict.fromkeys(cast(list[str], covering)))  # None is not in it
            notes.append(
                f"measurement_noise.regions[{i}] ({name}) lies inside {listed}, listed before it: the "
                f"first listed region that contains a point gives its R, so {name}'s R never applies"
            )
    return notes


def unknown_key(key, allowed: list[str]) -> str:
    """ "unknown key 'x' (did you mean 'y'?); allowed keys: ..." for a key the model does not have."""
    close = difflib.get_close_matches(str(key), allowed, n=1)
    return (
        f"unknown key {key!r}"
        + (f" (did you mean {close[0]!r}?)" if close else "")
        + (f"; allowed keys: {', '.join(allowed)}" if allowed else "")
    )


def _unknown(kind: str, name: str, known) -> str:
    close = difflib.get_close_matches(name, list(known), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return f"unknown {kind} {name!r}{hint}; defined: {', '.join(known) or 'none'}"


def build_problem(spec: ProblemFile, file: str = "<memory>", sha256: str = "") -> Problem:
    """Compile a validated file model into a `Problem` (cross-field checks, discretization, LQR)."""
    return _Builder(spec, file).build(sha256)
