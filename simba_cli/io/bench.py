"""Benchmark files: the per-trial log `trials.csv` (appended and flushed row by row) and the OMPL benchmark log.

`trials.csv` is the bench's only record of finished work: a row is written with one `write` call and
flushed to disk before the next trial is counted, so a bench killed at any moment leaves complete rows
(at worst a torn last line, which `read_trials` drops) and `--resume` can carry on from them.
"""

from __future__ import annotations

import csv
import io
import os
from dataclasses import dataclass
from pathlib import Path

from simba_cli.io.files import atomic_write_text

TRIAL_COLUMNS = (
    "problem",
    "formula",
    "planner",
    "trial",
    "seed",
    "success",
    "time_s",
    "iterations",
    "belief_vertices",
    "guide_vertices",
    "plan_steps",
    "error",
    "noise_rule",
    "mc_runs",
    "mc_satisfaction",
    "mc_violations",
    "guide_found",
    "plan_risk",
    "mission_bound",
    "first_cost",
    "plan_cost",
    "cost_history",
)
EARLIER_COLUMNS = (TRIAL_COLUMNS[:12], TRIAL_COLUMNS[:16], TRIAL_COLUMNS[:17], TRIAL_COLUMNS[:18], TRIAL_COLUMNS[:19])
"""The columns of benches run before noise rules and the Monte Carlo columns existed (read as the paper's rule),
before guide_found did, before plan_risk did, before mission_bound did, and before the cost columns did."""


@dataclass(frozen=True)
class TrialRecord:
    """One planner run of a bench: what `trials.csv` holds per row (None: not measured, e.g. after a crash).

    noise_rule: the belief model's rule; mc_*: with `simba bench --monte-carlo N`, the plan executed N times
    on the realistic closed loop: the fraction of runs whose whole trace satisfies the formula and the number
    of claimed formula literals below their threshold beyond sampling error (None without a plan or MC);
    guide_found: whether the guide (abs-based: its grid lead) found a path to acceptance (None for a planner
    with neither, and in benches from before the column); plan_risk: the gated rule's risk charged by the end of
    a found plan (docs/noise-rules.md; 0 under the paper's rule, None without a plan and in earlier benches);
    mission_bound: the found plan's certified lower bound on P(the run satisfies the formula) (docs/mission.md;
    None without a plan and in earlier benches); first_cost, plan_cost: the first and the returned plan's cost by
    the planner's `cost` objective (equal without --optimize; docs/optimize.md), cost_history its best cost over
    time as "seconds:cost seconds:cost ..." (None without a plan and in earlier benches)."""

    problem: str
    formula: str
    planner: str
    trial: int
    seed: int
    success: bool
    time_s: float | None
    iterations: int | None
    belief_vertices: int | None
    guide_vertices: int | None
    plan_steps: int | None
    error: str = ""
    noise_rule: str = "gated"
    mc_runs: int | None = None
    mc_satisfaction: float | None = None
    mc_violations: int | None = None
    guide_found: bool | None = None
    plan_risk: float | None = None
    mission_bound: float | None = None
    first_cost: float | None = None
    plan_cost: float | None = None
    cost_history: str | None = None

    @property
    def cost_curve(self) -> list[tuple[float, float]]:
        """cost_history as (seconds, cost) pairs (empty without one)."""
        if not self.cost_history:
            return []
        return [(float(t), float(c)) for t, c in (pair.split(":") for pair in self.cost_history.split())]


def record_key(record: TrialRecord) -> tuple[str, str, str, int]:
    """What identifies a trial across runs and resumes (a `TrialSpec.key`)."""
    return (record.problem, record.formula, record.planner, record.trial)


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _optional(text: str, kind):
    return None if text == "" else kind(text)


def trial_line(record: TrialRecord) -> str:
    """The CSV line (with its newline) of one record."""
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow([_cell(getattr(record, name)) for name in TRIAL_COLUMNS])
    return buffer.getvalue()


def header_line() -> str:
    return ",".join(TRIAL_COLUMNS) + "\n"


def current_format(path: str | Path) -> bool:
    """Whether the trials.csv at `path` (if any) has today's columns, so rows can be appended to it."""
    path = Path(path)
    if not path.exists():
        return True
    with open(path, encoding="utf-8") as fh:
        return fh.readline() in ("", header_line())


def parse_trials(text: str, *, source: str = "trials.csv") -> list[TrialRecord]:
    """Records from CSV text; a last line without its newline (torn by a kill) is ignored."""
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    reader = csv.DictReader(io.StringIO(text))
    if reader.fieldnames is not None and tuple(reader.fieldnames) not in (TRIAL_COLUMNS, *EARLIER_COLUMNS):
        raise ValueError(f"{source}: unexpected columns {reader.fieldnames}; expected {list(TRIAL_COLUMNS)}")
    records = []
    for row in reader:
        records.append(
            TrialRecord(
                problem=row["problem"],
                formula=row["formula"],
                planner=row["planner"],
                trial=int(row["trial"]),
                seed=int(row["seed"]),
                success=row["success"] == "true",
                time_s=_optional(row["time_s"], float),
                iterations=_optional(row["iterations"], int),
                belief_vertices=_optional(row["belief_vertices"], int),
                guide_vertices=_optional(row["guide_vertices"], int),
                plan_steps=_optional(row["plan_steps"], int),
                error=row["error"],
                noise_rule=row.get("noise_rule") or "paper",
                mc_runs=_optional(row.get("mc_runs", ""), int),
                mc_satisfaction=_optional(row.get("mc_satisfaction", ""), float),
                mc_violations=_optional(row.get("mc_violations", ""), int),
                guide_found=_optional(row.get("guide_found", ""), lambda text: text == "true"),
                plan_risk=_optional(row.get("plan_risk", ""), float),
                mission_bound=_optional(row.get("mission_bound", ""), float),
                first_cost=_optional(row.get("first_cost", ""), float),
                plan_cost=_optional(row.get("plan_cost", ""), float),
                cost_history=row.get("cost_history") or None,
            )
        )
    return records


def read_trials(path: str | Path) -> list[TrialRecord]:
    """The records of a `trials.csv` (empty when the file does not exist)."""
    path = Path(path)
    if not path.exists():
        return []
    return parse_trials(path.read_text(encoding="utf-8"), source=str(path))


def write_trials(path: str | Path, records) -> Path:
    """Replace `path` atomically with a header and `records` in the given order."""
    return atomic_write_text(path, header_line() + "".join(trial_line(r) for r in records))


class TrialLog:
    """`trials.csv` opened for appending: each record is one write, flushed and fsynced before returning.

    Opening it cuts a torn last line (left by a kill mid-write) so that appended rows start on a fresh line."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "a+", encoding="utf-8", newline="")
        self._file.seek(0)
        text = self._file.read()
        if text and not text.endswith("\n"):
            self._file.truncate(len(text[: text.rfind("\n") + 1].encode("utf-8")))
            text = text[: text.rfind("\n") + 1]
        if not text:
            self._write(header_line())

    def _write(self, line: str) -> None:
        self._file.seek(0, os.SEEK_END)
        self._file.write(line)
        self._file.flush()
        os.fsync(self._file.fileno())

    def append(self, record: TrialRecord) -> None:
        self._write(trial_line(record))

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> TrialLog:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


OMPL_RUN_PROPERTIES = (
    ("time", "REAL"),
    ("solved", "BOOLEAN"),
    ("seed", "INTEGER"),
    ("iterations", "INTEGER"),
    ("graph states", "INTEGER"),
    ("solution length", "REAL"),
)


def _ompl_value(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "1" if value else "0"
    return repr(value) if isinstance(value, float) else str(value)


def ompl_log_text(
    *,
    experiment: str,
    version: str,
    hostname: str,
    date: str,
    setup: str,
    cpuinfo: str,
    seed: int,
    time_limit: float | None,
    total_time: float,
    runs: dict[str, list[TrialRecord]],
) -> str:
    """An OMPL benchmark log (the format `ompl_benchmark_statistics.py` and Planner Arena read).

    `runs` maps planner name -> its records, one block per planner with the per-run properties
    OMPL_RUN_PROPERTIES; "graph states" is the belief tree's size, "solution length" the plan's steps.
    A missing measurement is an empty field (NULL in the database). Where trials record their cost over time
    (`cost_history`), each planner's block adds OMPL's progress properties "time" and "best cost", which
    Planner Arena plots as cost against time."""
    counts = {len(records) for records in runs.values()}
    lines = [
        f"simba version {version}",
        f"Experiment {experiment}",
        f"Running on {hostname}",
        f"Starting at {date}",
        "<<<|",
        *setup.rstrip("\n").splitlines(),
        "|>>>",
        "<<<|",
        *cpuinfo.rstrip("\n").splitlines(),
        "|>>>",
        f"{seed} is the random seed",
        f"{_ompl_value(float(time_limit)) if time_limit is not None else 'inf'} seconds per run",
        "0 MB per run",
    ]
    if len(counts) == 1:
        lines.append(f"{counts.pop()} runs per planner")
    lines += [f"{total_time!r} seconds spent to collect the data", "0 enum types", f"{len(runs)} planners"]
    for planner, records in runs.items():
        lines += [planner, "0 common properties", f"{len(OMPL_RUN_PROPERTIES)} properties for each run"]
        lines += [f"{name} {kind}" for name, kind in OMPL_RUN_PROPERTIES]
        lines.append(f"{len(records)} runs")
        for r in records:
            values = (
                r.time_s,
                r.success,
                r.seed,
                r.iterations,
                r.belief_vertices,
                None if r.plan_steps is None else float(r.plan_steps),
            )
            lines.append("".join(f"{_ompl_value(v)}; " for v in values))
        if any(r.cost_history for r in records):
            lines += ["2 progress properties for each run", "time REAL", "best cost REAL", f"{len(records)} runs"]
            lines += ["".join(f"{t!r},{c!r},;" for t, c in r.cost_curve) for r in records]
        lines.append(".")
    return "\n".join(lines) + "\n"
