"""The bench table for people: a rich Table for the terminal and markdown for summary.md (presentation only).

Per problem and formula, one line per planner: success %, mean time +- SEM and median with failed runs
counted at the time limit (the paper's convention), and the mean over successful runs; the best value of
each column within a formula is bold, as in the paper's Table I.
"""

from __future__ import annotations

import math
from itertools import groupby

from rich.console import JustifyMethod
from rich.table import Table

from simba_cli.bench.machine import numerics_line
from simba_cli.bench.stats import SummaryRow

NA = "NA"


def _t(x: float | None) -> str:
    if x is None:
        return NA
    return f"{x:.1f}" if abs(x) >= 10 else f"{x:.2f}"


def _mean(row: SummaryRow) -> str:
    if row.mean_time_s is None:
        return NA
    return _t(row.mean_time_s) + ("" if row.sem_time_s is None else f" ± {_t(row.sem_time_s)}")


def _success(row: SummaryRow) -> str:
    return f"{100 * row.success_rate:.0f} %" if row.trials else NA


# Column -> (value of a row, whether larger is better).
_RANKED = {
    "success": (lambda r: r.success_rate if r.trials else None, True),
    "mean": (lambda r: r.mean_time_s, False),
    "median": (lambda r: r.median_time_s, False),
    "mean_success": (lambda r: r.mean_success_time_s, False),
}


def best_cells(rows: list[SummaryRow]) -> set[tuple[int, str]]:
    """(index in rows, column) of the best values among the planners of one formula (ties all best);
    nothing when fewer than two planners have trials."""
    if sum(r.trials > 0 for r in rows) < 2:
        return set()
    best = set()
    for column, (value, larger) in _RANKED.items():
        values = [(i, value(r)) for i, r in enumerate(rows) if value(r) is not None]
        if values:
            target = (max if larger else min)(v for _, v in values)
            best |= {(i, column) for i, v in values if v == target}
    return best


def _formula_groups(rows) -> list[list[SummaryRow]]:
    return [list(g) for _, g in groupby(rows, key=lambda r: (r.problem, r.formula))]


def caption(summary) -> str:
    """What the numbers mean (the convention for failed runs included)."""
    limits = {r.time_limit_s for r in summary.rows}
    if limits == {None}:
        counted = "failed runs counted at their measured time (no time limit)"
    elif len(limits) == 1:
        counted = f"failed runs counted at the time limit ({limits.pop():g} s)"
    else:
        counted = "failed runs counted at their problem's time limit"
    problems = {
        rule: sorted({r.problem for r in summary.rows if r.noise_rule == rule})
        for rule in sorted({r.noise_rule for r in summary.rows})
    }
    rules = (
        ", ".join(problems)
        if len(problems) == 1
        else ", ".join(f"{rule} ({', '.join(names)})" for rule, names in problems.items())
    )
    text = (
        f"Times in seconds: mean ± standard error of the mean, and median, over all trials with {counted}, "
        "as in the paper's Table I; 'mean of successes' over successful runs only; best per formula in bold. "
        f"Noise rule: {rules}."
    )
    if any(r.mean_risk is not None for r in summary.rows):
        text += " 'risk': the mean risk the gated rule charged by the end of the found plans (docs/noise-rules.md)."
    if _improved(summary):
        text += " 'cost': the found plans' mean cost, first plan → returned plan (docs/optimize.md)."
    if any(r.mean_mission is not None for r in summary.rows):
        text += (
            " 'mission': the found plans' mean certified bound on P(the run satisfies the formula) (docs/mission.md)."
        )
    if any(r.mc_trials for r in summary.rows):
        text += (
            " Monte Carlo: each plan executed on the realistic closed loop; 'traces' is the mean fraction of "
            "runs whose whole trace satisfies the formula, 'violating' the plans with a claimed literal "
            "below its threshold beyond sampling error."
        )
    return text


def _monte_carlo(row: SummaryRow) -> str:
    if not row.mc_trials:
        return NA
    return f"{row.mean_satisfaction:.3f} ({row.violating_trials}/{row.mc_trials} violating)"


def _risk(row: SummaryRow) -> str:
    return NA if row.mean_risk is None else f"{row.mean_risk:.3g}"


def _cost(row: SummaryRow) -> str:
    if row.mean_cost is None or row.mean_first_cost is None:
        return NA
    return f"{row.mean_first_cost:.4g} → {row.mean_cost:.4g}"


def _improved(summary) -> bool:
    """Whether the table shows a cost column: some row's plans were improved (first and final cost differ)."""
    return any(r.mean_cost is not None and r.mean_cost != r.mean_first_cost for r in summary.rows)


def _mission(row: SummaryRow) -> str:
    # floored, as every certified bound is shown: never rounded up to a target it misses
    return NA if row.mean_mission is None else f"{math.floor(row.mean_mission * 1000) / 1000:.3f}"


def _cells(row: SummaryRow) -> dict[str, str]:
    return {
        "success": _success(row),
        "mean": _mean(row),
        "median": _t(row.median_time_s),
        "mean_success": _t(row.mean_success_time_s),
    }


def render_table(summary) -> Table:
    """The table as a rich Table (a section per problem and formula)."""
    errors = any(r.errors for r in summary.rows)
    checked = any(r.mc_trials for r in summary.rows)
    risked = any(r.mean_risk is not None for r in summary.rows)
    certified = any(r.mean_mission is not None for r in summary.rows)
    improved = _improved(summary)
    table = Table(
        title="simba bench" + ("" if summary.complete else " (incomplete)"),
        caption=caption(summary),
        caption_justify="left",
    )
    columns: tuple[tuple[str, JustifyMethod], ...] = (
        ("problem", "left"),
        ("formula", "left"),
        ("planner", "left"),
        ("trials", "right"),
        ("success", "right"),
        ("mean ± SEM", "right"),
        ("median", "right"),
        ("mean of successes", "right"),
    )
    for name, justify in columns:
        table.add_column(name, justify=justify)
    if risked:
        table.add_column("risk", justify="right")
    if certified:
        table.add_column("mission", justify="right")
    if improved:
        table.add_column("cost", justify="right")
    if checked:
        table.add_column("traces (MC)", justify="right")
    if errors:
        table.add_column("errors", justify="right")
    for group in _formula_groups(summary.rows):
        best = best_cells(group)
        for i, row in enumerate(group):
            cells = _cells(row)
            styled = [f"[bold]{cells[c]}[/bold]" if (i, c) in best else cells[c] for c in _RANKED]
            table.add_row(
                row.problem if i == 0 else "",
                row.formula if i == 0 else "",
                row.planner,
                str(row.trials),
                *styled,
                *([_risk(row)] if risked else []),
                *([_mission(row)] if certified else []),
                *([_cost(row)] if improved else []),
                *([_monte_carlo(row)] if checked else []),
                *([str(row.errors)] if errors else []),
            )
        table.add_section()
    return table


def _md_row(cells) -> str:
    return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"


def _bold(text: str, on: bool) -> str:
    return f"**{text}**" if on and text != NA else text


def summary_markdown(summary) -> str:
    """summary.md: the command, the full table, and the paper's layout (planners x formulas) per problem."""
    lines = ["# simba bench", "", "```", summary.command, "```", ""]
    if not summary.complete:
        lines += ["*Incomplete: the bench is running or was interrupted; `--resume` finishes it.*", ""]
    machine = summary.machine
    lines += [
        f"Machine: {machine['cpu']}, {machine['nproc']} cores ({machine['system']}, Python "
        f"{machine['python']}, simba {machine['simba']})."
        + (f" Numerics: {numerics_line(machine)}." if machine.get("numerics") else ""),
        "",
        caption(summary),
        "",
    ]
    errors = any(r.errors for r in summary.rows)
    checked = any(r.mc_trials for r in summary.rows)
    risked = any(r.mean_risk is not None for r in summary.rows)
    certified = any(r.mean_mission is not None for r in summary.rows)
    improved = _improved(summary)
    header = (
        ["problem", "formula", "planner", "trials", "success", "mean ± SEM (s)", "median (s)", "mean of successes (s)"]
        + (["risk"] if risked else [])
        + (["mission"] if certified else [])
        + (["cost"] if improved else [])
        + (["traces (MC)"] if checked else [])
        + (["errors"] if errors else [])
    )
    lines += [_md_row(header), _md_row(["---"] * len(header))]
    for group in _formula_groups(summary.rows):
        best = best_cells(group)
        for i, row in enumerate(group):
            cells = _cells(row)
            lines.append(
                _md_row(
                    [
                        row.problem,
                        row.formula,
                        row.planner,
                        row.trials,
                        *(_bold(cells[c], (i, c) in best) for c in _RANKED),
                        *([_risk(row)] if risked else []),
                        *([_mission(row)] if certified else []),
                        *([_cost(row)] if improved else []),
                        *([_monte_carlo(row)] if checked else []),
                        *([row.errors] if errors else []),
                    ]
                )
            )
    lines += ["", "## Paper layout (success, mean ± SEM in s)", ""]
    for problem, grouped in groupby(summary.rows, key=lambda r: r.problem):
        rows = list(grouped)
        formulas = list(dict.fromkeys(r.formula for r in rows))
        planners = list(dict.fromkeys(r.planner for r in rows))
        cell = {(r.formula, r.planner): r for r in rows}
        winners = {
            (group[i].formula, group[i].planner, c) for group in _formula_groups(rows) for i, c in best_cells(group)
        }
        lines += [f"**{problem}**", "", _md_row(["planner", *formulas]), _md_row(["---"] * (len(formulas) + 1))]
        for planner in planners:
            out = [planner]
            for formula in formulas:
                entry = cell.get((formula, planner))
                if entry is None:
                    out.append("")
                    continue
                success = _bold(_success(entry), (formula, planner, "success") in winners)
                mean = _bold(_mean(entry), (formula, planner, "mean") in winners)
                out.append(f"{success}, {mean}" if entry.successes else success)
            lines.append(_md_row(out))
        lines.append("")
    return "\n".join(lines)
