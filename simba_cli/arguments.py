"""The command line's argument checks: what a flag must be before any work starts (writable outputs, distinct
files, time limits, selections, waypoints, `--set` overrides), as bad input naming the flag. Commands in
cli.py call these; the rules about problems, formulas and plans themselves live in the library."""

from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path
from typing import Optional, TypeVar

from simba_cli.errors import PlanningError, SpecError
from simba_cli.io.files import check_writable
from simba_cli.problem.documents import MAX_DATA_BYTES, read_document
from simba_cli.problem.loader import planner_options
from simba_cli.problem.model import MAX_PLAN_STEPS, MAX_SECONDS, PlannerOptions

_Every = TypeVar("_Every", bound=tuple[str, ...] | None)


def writable(path: Optional[Path], option: str) -> None:
    """Bad input (before any work starts) unless a file can be written at `path`; None and '-' pass."""
    if path is not None and str(path) != "-":
        check_writable(path, option)


def distinct(inputs: dict[str, Optional[Path]], outputs: dict[str, Optional[Path]]) -> None:
    """Bad input when an output file is also an input file, or two outputs are one file (the second write would
    replace the first)."""

    def files(given: dict[str, Optional[Path]]) -> list[tuple[str, Path]]:
        return [
            (option, path.resolve())
            for option, path in given.items()
            if path is not None and str(path) != "-" and (path.is_file() or not path.exists())
        ]

    seen = {path: option for option, path in files(inputs)}
    for option, path in files(outputs):
        if path in seen:
            raise SpecError(
                f"is also given as {seen[path]}; give each output its own file", file=str(path), field=option
            )
        seen[path] = option


@contextmanager
def naming_the_problem(problem, field: str):
    """A PlanningError (the planner cannot run on this problem as asked) becomes bad input naming the file."""
    try:
        yield
    except PlanningError as exc:
        raise SpecError(str(exc), file=problem.path, field=field) from None


def task(problem, name: Optional[str], ltlf: Optional[str]) -> tuple[str, str]:
    """The LTLf text to plan for (--ltlf, or the formula `name`, default `Problem.formula_name`'s) and where it
    comes from, for error messages: --ltlf or formulas.NAME."""
    if name is not None and ltlf is not None:
        raise SpecError("give --formula or --ltlf, not both", field="--formula")
    if ltlf is not None:
        return ltlf, "--ltlf"
    name = problem.formula_name(name)
    return problem.formulas[name], f"formulas.{name}"


def read_json(path: Path, what: str) -> dict:
    doc, _ = read_document(path, what=what, limit=MAX_DATA_BYTES, json_only=True)
    if not isinstance(doc, dict):
        raise SpecError(f"the {what} must hold a JSON object, got {type(doc).__name__}", file=str(path))
    return doc


def selection(value: str | None, every: _Every, what: str) -> tuple[str, ...] | _Every:
    """A comma-separated list, or `all` (None: every one)."""
    if value is None or value.strip() == "all":
        return every
    names = tuple(x.strip() for x in value.split(",") if x.strip())
    if not names:
        raise SpecError(f"--{what} needs at least one name, or all", field=f"--{what}")
    return names


def json_path(output: Path | None, what: str, option: str, *, stdout: bool = False) -> None:
    """A JSON output must be named .json (or, where `stdout`, be -): a .csv or .yaml name would hold JSON."""
    if output is None or (stdout and str(output) == "-") or output.suffix.lower() == ".json":
        return
    raise SpecError(
        f"{what} is JSON: give a .json path{' or - for stdout' if stdout else ''}, not {output}", field=option
    )


def check_time_limit(seconds: float | None, option: str) -> None:
    """A time limit must be a number of seconds above 0 and at most MAX_SECONDS (one message for every bad value,
    nan included, which a range check of the option would call too large)."""
    if seconds is not None and not 0 < seconds <= MAX_SECONDS:
        raise SpecError(f"must be above 0 s and at most {MAX_SECONDS:g} s (got {seconds:g})", field=option)


def planner_settings(problem, settings: list[str], flags: dict | None = None) -> PlannerOptions:
    """The problem's planner defaults with `--set key=value` overrides (`problem.loader.planner_options`), then
    the options a command's own flags set (`flags`, those not None: e.g. `--optimize`)."""
    update = {}
    for item in settings:
        key, sep, value = item.partition("=")
        if not sep:
            raise SpecError(f"--set expects key=value, got {item!r}", field="--set")
        update[key.strip()] = value.strip()
    update.update({key: value for key, value in (flags or {}).items() if value is not None})
    return planner_options(problem, update, "--set")


def waypoint(text: str) -> tuple[list[float], int]:
    """A `--via X,Y[,Z][@STEPS]` value: the waypoint's coordinates and the steps to dwell there (0 without @),
    a whole number up to MAX_PLAN_STEPS, as --hold is."""
    where, at, steps = text.partition("@")
    try:
        coordinates = [float(x) for x in where.split(",")]
    except ValueError:
        raise SpecError(
            f"a waypoint is comma-separated coordinates such as 12.5,40, optionally with @STEPS to dwell there, "
            f"got {text!r}",
            field="--via",
        ) from None
    if not at:
        return coordinates, 0
    digits = steps.strip()
    if not (digits.isascii() and digits.isdigit()) or int(digits) > MAX_PLAN_STEPS:
        raise SpecError(
            f"the steps to dwell at a waypoint follow @ as a whole number from 0 to {MAX_PLAN_STEPS:,}, such as "
            f"12.5,40@8, got {text!r}",
            field="--via",
        )
    return coordinates, int(digits)
