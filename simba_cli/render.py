"""How the `simba` command shows the library's results on a terminal (rich text and tables): the problem info,
the check report and the planner's live status. What is shown is computed by the library; this only lays it out."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.live import Live
from rich.markup import escape
from rich.table import Table

from simba_cli.check import mission_text
from simba_cli.planning import PlanStatus
from simba_cli.planning.cost import cost_text


def show_info(out: Console, summary: dict) -> None:
    """`simba info`'s text: the problem summary of `planning.problem_info` as lines and tables."""
    dims = summary["dimensions"]
    out.print(f"[bold]{escape(summary['name'])}[/bold]  {escape(str(summary['file']))}")
    if summary["description"]:
        out.print(summary["description"], highlight=False)
    out.print(
        f"state n={dims['n']}, control m={dims['m']}, measurement p={dims['p']}, "
        f"workspace {dims['workspace']}D {summary['workspace']}, dt={summary['dt']:g} s",
        highlight=False,
    )
    for note in summary["notes"]:
        out.print(f"note: {note}", highlight=False)
    ctrl = summary["controller"]
    out.print(
        f"controller K ({'from LQR weights' if ctrl['source'] == 'lqr' else 'given'}): "
        f"{np.round(np.asarray(ctrl['K']), 4).tolist()}",
        highlight=False,
    )
    out.print(
        f"closed loop A - BK: spectral radius {ctrl['closed_loop_spectral_radius']:.4f} (stable); overshoot "
        f"{ctrl['fix_overshoot']:.3g} of a position offset past the nominal"
        + (" (found plans are run in simulation before they are returned)" if ctrl["execution_judged"] else ""),
        highlight=False,
    )

    measure = "area" if dims["workspace"] == 2 else "volume"
    regions = Table("region", "kind", "pieces", measure, title="Regions", title_justify="left")
    for r in summary["regions"]:
        regions.add_row(r["name"], r["kind"], str(r["pieces"]), f"{r[measure]:g}")
    out.print(regions)

    props = Table(
        "proposition",
        "region",
        "probability",
        "inside needs std <=",
        "std that suffices",
        title="Propositions",
        title_justify="left",
    )
    tightest = summary["tightest_spread"]
    for p in summary["propositions"]:
        never = " (no belief is that tight)" if tightest > p["spread_limit"] else ""
        needs = f"{p['spread_limit']:.3g}{never}" if p["needed_inside"] else "- (no formula needs it inside)"
        props.add_row(
            p["name"],
            p["region"],
            f"{p['probability']:g}",
            needs,
            f"{p['spread_enough']:.3g}" if p["needed_inside"] else "-",
        )
    out.print(props)
    out.print(
        f"no belief's position std gets below {tightest:.3g} in any direction (the start's, or the filter's "
        "with the map's smallest R everywhere)",
        highlight=False,
    )

    noise_rule = summary["noise"]["rule"]
    budget = summary["noise"]["budget"]
    rule = (
        "paper: the R of the first region containing the nominal mean"
        if noise_rule != "gated"
        else f"gated: a region's R while the belief is in it with probability >= 1 - {summary['noise']['gate']:.4g}, "
        "the rest charged to later labels"
        if budget is None
        else f"gated, planned allocation: a region's R while the belief is in it with probability >= 1 - the "
        f"step's gate, a share the search picks of the risk budget {budget:.4g} left (at least "
        f"{summary['noise']['gate']:.4g} at risk 0); the risk is charged to later labels"
    )
    matrices = [entry["R"] for entry in summary["noise"]["regions"]] + [summary["noise"]["default"]]
    diagonal = all(np.count_nonzero(np.asarray(R) - np.diag(np.diag(R))) == 0 for R in matrices)
    noise = Table(
        "where", "R (diagonal)" if diagonal else "R (rows)", title="Measurement noise R(x)", title_justify="left"
    )
    names = [f"in {entry['region']}" for entry in summary["noise"]["regions"]] + ["elsewhere"]
    for name, R in zip(names, matrices, strict=True):
        noise.add_row(name, _fmt_vec(np.diag(R)) if diagonal else "; ".join(_fmt_vec(row) for row in R))
    out.print(noise)
    out.print(f"noise rule: {rule}", highlight=False)

    formulas = Table("formula", "LTLf", title="Formulas", title_justify="left")
    for name, text in summary["formulas"].items():
        mark = " (default)" if name == summary["default_formula"] else ""
        formulas.add_row(name + mark, text)
    out.print(formulas)
    planner = summary["planner"]
    out.print(
        f"planner defaults: steer_lookahead {planner['steer_lookahead']:.3g}, max_steps {planner['max_steps']}, "
        f"guide_max_steps {planner['guide_max_steps']}, guide_radius {planner['guide_radius']:.3g}, time_limit "
        f"{planner['time_limit']:g} s (derived from the problem where the file leaves them out)",
        highlight=False,
    )


def _fmt_vec(values: Iterable[float]) -> str:
    return "[" + ", ".join(f"{v:g}" for v in values) + "]"


def show_plan(out: Console, result, seed: int, written: Path | None, tree: Path | None) -> None:
    """`simba plan`'s text: the outcome and run sizes, the mission bound and cost of a found plan, the failure
    report, and the files written."""
    steps = len(result.nominal_states) if result.has_steps else 0
    head = "plan found" if result.success else f"no plan: {result.reason}"
    out.print(
        f"{head}  ({result.planner}, {result.noise_rule} noise rule, seed {seed}, {result.stats.time_s:.2f} s, "
        f"{result.stats.iterations} iterations, "
        + (
            f"{result.stats.restarts} restart{'s' if result.stats.restarts > 1 else ''}, "
            if result.stats.restarts
            else ""
        )
        + f"belief tree {result.stats.belief_tree_size}, guide tree {result.stats.guide_tree_size}"
        + (
            f", {steps - 1} steps, risk {result.verification.risk[-1]:.3g}"
            if result.verification and result.success
            else ""
        )
        + ")",
        highlight=False,
    )
    if result.mission is not None:
        out.print(f"  {mission_text(result.mission)}", highlight=False, soft_wrap=True)
    if result.cost is not None and result.success:
        out.print(f"  {cost_text(result.cost)}", highlight=False, soft_wrap=True)
    if result.report is not None:
        out.print(f"  {result.report.text}", highlight=False, soft_wrap=True)
    if written is not None:
        out.print(
            f"wrote {written}" + ("" if result.success else " (partial: does not satisfy the task)"), highlight=False
        )
    if tree is not None:
        out.print(f"wrote {tree} (search trees)", highlight=False)


def show_check(out: Console, report, mc) -> None:
    """`simba check`'s text: the static check's verdict and differences, and the Monte Carlo table if run."""
    style = "green" if report.ok else "bold red"
    out.print(
        f"[{style}]{report.summary}[/{style}]  (largest relative belief difference {report.max_relative_error:.1e})",
        highlight=False,
    )
    if report.differences:
        table = Table("step", "field", "what differs", title="Differences", title_justify="left")
        for d in report.differences:
            table.add_row(str(d.k), d.field, d.message)
        out.print(table)
    if mc is None:
        return
    filter_text = {
        "true": "R at the true state",
        "plan": "the plan's R, better fixes degraded",
        "estimate": "R at the estimate",
        "nominal": "the plan's R",
    }[mc.filter_noise]
    table = Table(
        "literal",
        "read",
        "step",
        "empirical",
        f"{mc.confidence:.0%} interval",
        "bound",
        "threshold",
        title=f"Monte Carlo: {mc.runs} runs, filter noise {filter_text}",
        title_justify="left",
    )
    for c in mc.worst():
        mark = "bold red" if c.below_threshold and c.in_formula else ("yellow" if c.below_threshold else "")
        cells = [
            c.atom,
            "yes" if c.in_formula else "no",
            str(c.k),
            f"{c.probability:.4f}",
            f"[{c.low:.4f}, {c.high:.4f}]",
            f"{c.bound:.4f}",
            f"{c.threshold:g}",
        ]
        table.add_row(*(f"[{mark}]{x}[/{mark}]" if mark else x for x in cells))
    out.print(table)
    out.print(
        "per literal its worst step; read: whether the formula's DFA reads it; bound: the plan's lower bound",
        highlight=False,
    )
    interval = f"[{mc.satisfied_interval[0]:.4f}, {mc.satisfied_interval[1]:.4f}]"
    if report.mission is None:
        out.print(f"runs whose own trace satisfies the formula: {mc.satisfaction:.4f} {interval}", highlight=False)
    else:
        missed = mc.satisfied_interval[1] < report.mission.probability
        style = "bold red" if missed else "green"
        out.print(
            f"[{style}]{mission_text(report.mission)}; Monte Carlo {mc.satisfaction:.4f} {interval}"
            + (" BELOW THE BOUND beyond sampling error" if missed else "")
            + f"[/{style}]",
            highlight=False,
            soft_wrap=True,
        )
    for c in mc.violations:
        out.print(
            f"[bold red]VIOLATION step {c.k} {c.atom}: {c.probability:.4f} < {c.threshold:g} beyond "
            f"sampling error (interval [{c.low:.4f}, {c.high:.4f}])[/bold red]",
            highlight=False,
        )
    if mc.other_shortfalls:
        out.print(
            f"[yellow]{len(mc.other_shortfalls)} claimed literals the formula does not read fall below "
            "their threshold[/yellow]",
            highlight=False,
        )


class LiveStatus:
    """Renders `PlanStatus` updates as one refreshing line on stderr (only on a terminal)."""

    def __init__(self, err: Console):
        self.live = Live(console=err, refresh_per_second=8, transient=True)

    def __enter__(self):
        self.live.__enter__()
        return self

    def __exit__(self, *exc):
        self.live.__exit__(*exc)

    def __call__(self, status: PlanStatus) -> None:
        limit = f"/{status.time_limit:g}" if status.time_limit else ""
        guide = "found" if status.guide_found else "searching"
        self.live.update(
            f"[bold]{status.planner}[/bold] {status.elapsed:6.1f}{limit} s  iteration {status.iteration}  "
            f"task plan {'-'.join(map(str, status.task_plan)) or '-'}  belief tree {status.belief_tree_size}  "
            f"guide tree {status.guide_tree_size} ({guide})  best distance {status.best_distance}"
        )
