"""`run_bench`: expand the settings into trials, skip those already in trials.csv (--resume), run the rest in
worker processes or on a Dask cluster, and keep trials.csv, summary.json and summary.md up to date.

Every finished trial is appended to trials.csv (flushed) before anything else happens, and the summary files
are rewritten atomically after it, so an interrupted bench (Ctrl-C, SIGTERM, a kill) loses no finished trial
and `--resume` runs exactly the missing ones; the table of a resumed bench equals that of an uninterrupted
one because a trial's seed depends only on its names and index. When all trials are done, trials.csv is
rewritten in table order, so its content does not depend on the number of workers.
"""

from __future__ import annotations

import json
import platform
import shlex
import signal
import threading
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from datetime import datetime
from pathlib import Path

from simba_cli import __version__
from simba_cli.bench.config import BenchConfig, BenchPlan, TrialSpec, default_jobs, prepare
from simba_cli.bench.machine import machine_info, numerics_line
from simba_cli.bench.stats import SummaryRow, summarize
from simba_cli.bench.table import summary_markdown
from simba_cli.bench.trial import run_trial
from simba_cli.bench.workers import dask_client, run_dask, run_local
from simba_cli.errors import SpecError, Terminated
from simba_cli.io.bench import (
    TrialLog,
    TrialRecord,
    current_format,
    ompl_log_text,
    read_trials,
    record_key,
    write_trials,
)
from simba_cli.io.files import atomic_write_text


@dataclass(frozen=True)
class BenchUpdate:
    """Progress of a bench, passed to the `progress` callback at the start and after every finished trial.

    total: trials this run executes (resumed ones not included); done, successes, errors: among them."""

    total: int
    done: int
    successes: int
    errors: int
    resumed: int
    record: TrialRecord | None = None


@dataclass(frozen=True)
class BenchSummary:
    """The table of a bench and where its files are."""

    command: str
    time_limit_s: float | None
    rows: tuple[SummaryRow, ...]
    out: Path
    complete: bool
    settings: dict
    machine: dict

    def to_json(self) -> dict:
        return {
            "command": self.command,
            "time_limit_s": self.time_limit_s,
            "complete": self.complete,
            **self.settings,
            "machine": self.machine,
            "rows": [asdict(r) for r in self.rows],
        }


def command_line(config: BenchConfig) -> str:
    """The `simba bench` command equivalent to `config` (recorded when the caller gives none)."""
    parts = ["simba", "bench", *map(str, config.problems)]
    if config.formulas is not None:
        parts += ["--formulas", ",".join(config.formulas)]
    parts += ["--planners", ",".join(config.planners), "--trials", str(config.trials)]
    if config.time_limit is not None:
        parts += ["--time-limit", f"{config.time_limit:g}"]
    if config.max_iterations is not None:
        parts += ["--max-iterations", str(config.max_iterations)]
    parts += ["--seed", str(config.seed)]
    parts += ["--noise-rule", config.noise_rule] if config.noise_rule else []
    parts += ["--monte-carlo", str(config.monte_carlo)] if config.monte_carlo else []
    parts += ["--mission", f"{config.mission:g}"] if config.mission is not None else []
    parts += ["--optimize"] if config.optimize else []
    parts += ["--scheduler", config.scheduler] if config.scheduler else ["--jobs", str(config.jobs or default_jobs())]
    parts += ["--out", str(config.out)]
    parts += ["--ompl-log"] if config.ompl_log else []
    return shlex.join(parts)


def _settings(config: BenchConfig, plan: BenchPlan, stored: dict | None) -> dict:
    """The settings a resumed bench must share with the first run; problems of earlier runs are kept."""
    problems = {p["name"]: p for p in (stored or {}).get("problems", [])}
    for problem in plan.problems:
        problems[problem.name] = {
            "name": problem.name,
            "path": problem.path,
            "sha256": problem.sha256,
            "time_limit_s": plan.time_limits[problem.name],
            "noise_rule": problem.noise.rule,
            "gate": problem.noise.gate,
            "budget": problem.noise.budget,
            "mission": problem.mission_probability,
            "optimize": problem.planner.optimize,
        }
    return {
        "seed": config.seed,
        "max_iterations": config.max_iterations,
        "monte_carlo": config.monte_carlo,
        "problems": list(problems.values()),
    }


def _check_resume(
    config: BenchConfig, plan: BenchPlan, stored: dict | None, records: list[TrialRecord], out: Path
) -> None:
    """Refuse to mix trials made with other settings into one table."""

    def refuse(what: str) -> None:
        raise SpecError(
            f"cannot resume: {what}; use another --out for a different protocol", file=str(out / "trials.csv")
        )

    if stored is not None:
        for name in ("seed", "max_iterations", "monte_carlo"):
            if stored.get(name, 0 if name == "monte_carlo" else None) != getattr(config, name):
                refuse(f"the bench was started with {name} {stored.get(name)}, not {getattr(config, name)}")
        before = {p["name"]: p for p in stored.get("problems", [])}
        for problem in plan.problems:
            old = before.get(problem.name)
            if old is None:
                continue
            if old["sha256"] != problem.sha256:
                refuse(f"problem {problem.name} changed since the bench started ({problem.path})")
            if old["time_limit_s"] != plan.time_limits[problem.name]:
                refuse(
                    f"problem {problem.name} was run {_limit_words(old['time_limit_s'])}, "
                    f"not {_limit_words(plan.time_limits[problem.name])}"
                )
            if old.get("optimize", False) != problem.planner.optimize:
                refuse(f"problem {problem.name} was run with optimize {old.get('optimize', False)}")
            if old.get("mission") != problem.mission_probability:
                refuse(
                    f"problem {problem.name} was run with mission target {old.get('mission')}, "
                    f"not {problem.mission_probability}"
                )
            if old.get("noise_rule", "paper") != problem.noise.rule:
                refuse(
                    f"problem {problem.name} was run under the {old.get('noise_rule', 'paper')} noise rule, "
                    f"not {problem.noise.rule}"
                )
    seeds = {spec.key: spec.seed for spec in plan.trials}
    for r in records:
        key = record_key(r)
        if key in seeds and seeds[key] != r.seed:
            refuse(f"trial {key} has seed {r.seed}, but --seed {config.seed} gives {seeds[key]}")


def _limit_words(seconds: float | None) -> str:
    """A stored time limit in words: 'with time limit 5 s', or 'without a time limit' (iteration budgets)."""
    return "without a time limit" if seconds is None else f"with time limit {seconds:g} s"


def _groups(plan: BenchPlan, records: list[TrialRecord]) -> list[tuple[str, str, str]]:
    """Table order: the bench's own (problem, formula, planner) groups, then any others found in trials.csv."""
    groups = [(problem, formula, planner) for problem, formula in plan.pairs for planner in plan.planners]
    seen = set(groups)
    for r in records:
        g = (r.problem, r.formula, r.planner)
        if g not in seen:
            seen.add(g)
            groups.append(g)
    return groups


@contextmanager
def _sigterm_as_interrupt():
    """SIGTERM raises `Terminated` (a KeyboardInterrupt, as Ctrl-C) while the bench runs, so it stops the same clean
    way and the CLI exits 143."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(_signum, _frame):
        raise Terminated("SIGTERM")

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def run_bench(
    config: BenchConfig,
    progress: Callable[[BenchUpdate], None] | None = None,
    *,
    trial_fn: Callable[[TrialSpec], TrialRecord] = run_trial,
) -> BenchSummary:
    """Run a bench and return its table; files go to `config.out` (see the module docstring).

    trial_fn runs one trial inside a worker (module-level, so it can be pickled); the planner by default.
    Raises SpecError for bad settings or an incompatible resume; KeyboardInterrupt propagates after the
    workers are stopped, with every finished trial in trials.csv."""
    plan = prepare(config)
    out = Path(config.out)
    csv_path, json_path = out / "trials.csv", out / "summary.json"
    records = read_trials(csv_path)
    stored = json.loads(json_path.read_text(encoding="utf-8")) if json_path.exists() else None
    if records and not config.resume:
        raise SpecError(
            "holds trials of an earlier bench: pass --resume to continue it, or choose another --out",
            file=str(csv_path),
        )
    if config.resume:
        _check_resume(config, plan, stored, records, out)
    else:
        stored = None
    done = {record_key(r) for r in records}
    todo = [spec for spec in plan.trials if spec.key not in done]
    settings = _settings(config, plan, stored)
    time_limits = {p["name"]: p["time_limit_s"] for p in settings["problems"]}
    limits = {time_limits[p.name] for p in plan.problems}
    common_limit = limits.pop() if len(limits) == 1 else None
    command = config.command or command_line(config)
    machine = machine_info()
    groups = _groups(plan, records)
    started = datetime.now()

    def summary(complete: bool) -> BenchSummary:
        rows = summarize(records, groups, time_limits)
        result = BenchSummary(command, common_limit, tuple(rows), out, complete, settings, machine)
        atomic_write_text(json_path, json.dumps(result.to_json(), indent=2) + "\n")
        atomic_write_text(out / "summary.md", summary_markdown(result))
        return result

    counts = {"done": 0, "successes": 0, "errors": 0}

    def finished(record: TrialRecord) -> None:
        log.append(record)
        records.append(record)
        counts["done"] += 1
        counts["successes"] += record.success
        counts["errors"] += bool(record.error)
        summary(complete=False)
        if progress is not None:
            progress(BenchUpdate(len(todo), **counts, resumed=len(plan.trials) - len(todo), record=record))

    client = dask_client(config.scheduler) if config.scheduler else None
    out.mkdir(parents=True, exist_ok=True)
    if records and not current_format(csv_path):
        write_trials(csv_path, records)  # an earlier bench's columns: rewrite before appending rows
    with _sigterm_as_interrupt(), TrialLog(csv_path) as log:
        summary(complete=False)
        if progress is not None:
            progress(BenchUpdate(len(todo), 0, 0, 0, resumed=len(plan.trials) - len(todo)))
        if client is not None:
            run_dask(todo, trial_fn, client, finished)
        else:
            run_local(todo, trial_fn, config.jobs or default_jobs(), finished)
    order = {g: i for i, g in enumerate(groups)}
    records.sort(key=lambda r: (order[(r.problem, r.formula, r.planner)], r.trial))
    write_trials(csv_path, records)
    if config.ompl_log:
        write_ompl_logs(out / "ompl", plan, records, config.seed, time_limits, command, machine, started)
    return summary(complete=True)


def write_ompl_logs(
    folder: Path,
    plan: BenchPlan,
    records: list[TrialRecord],
    seed: int,
    time_limits: dict[str, float | None],
    command: str,
    machine: dict,
    started: datetime,
) -> list[Path]:
    """One OMPL benchmark log per (problem, formula) of the bench: `folder/PROBLEM-FORMULA.log`."""
    paths = []
    problems = {p.name: p for p in plan.problems}
    for name, formula in plan.pairs:
        problem = problems[name]
        runs = {
            planner: [r for r in records if (r.problem, r.formula, r.planner) == (name, formula, planner)]
            for planner in plan.planners
        }
        setup = "\n".join(
            [
                f"problem {name}: {problem.path} (sha256 {problem.sha256})",
                f"formula {formula}: {problem.formulas[formula]}",
                f"command: {command}",
            ]
        )
        text = ompl_log_text(
            experiment=f"{name}-{formula}",
            version=__version__,
            hostname=platform.node() or "localhost",
            date=started.strftime("%Y-%m-%d %H:%M:%S"),
            setup=setup,
            cpuinfo=f"{machine['cpu']}, {machine['nproc']} cores, {machine['system']}\n{numerics_line(machine)}",
            seed=seed,
            time_limit=time_limits[name],
            total_time=sum(r.time_s or 0.0 for rs in runs.values() for r in rs),
            runs=runs,
        )
        paths.append(atomic_write_text(folder / f"{name}-{formula}.log", text))
    return paths


__all__ = ["BenchSummary", "BenchUpdate", "command_line", "run_bench", "write_ompl_logs"]
