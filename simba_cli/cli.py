"""The `simba` command line: parse flags, call the library, print. No algorithm lives here.

Exit codes: 0 ok; 1 the job ran but did not succeed (no plan found, a check failed); 2 bad input;
130 interrupted (SIGINT, Ctrl-C); 143 terminated (SIGTERM).
"""

from __future__ import annotations

import difflib
import json
import os
import signal
import sys
import threading
import traceback
from contextlib import contextmanager
from pathlib import Path
from typing import Literal, Optional

import numpy as np
import typer
from pydantic import ValidationError
from rich.console import Console
from rich.live import Live
from rich.markup import escape
from rich.table import Table
from typer.core import TyperGroup

from simba_cli import __version__
from simba_cli.bench import BenchConfig, render_table, run_bench
from simba_cli.bench.progress import RichBenchProgress
from simba_cli.check import check_plan, monte_carlo
from simba_cli.errors import CheckError, FormulaError, PlanningError, SimbaError, SpecError, Terminated
from simba_cli.geometry import spread_limit, sufficient_spread, tightest_spread
from simba_cli.io.files import atomic_write_text, check_writable, check_writable_dir
from simba_cli.io.plan import MAX_PLAN_STEPS, check_trees, load_plan, plan_text, run_summary, tree_document
from simba_cli.logic import (
    atoms_of,
    build_dfa,
    check_formulas,
    dfa_to_dot,
    dfa_to_json,
    dfa_to_text,
    parse,
    problem_dfa,
    problem_notes,
    unsatisfiable,
)
from simba_cli.planning import PLANNERS, PlanStatus
from simba_cli.planning import plan as run_plan
from simba_cli.planning.space import resolve_options
from simba_cli.planning.waypoints import steer_plan
from simba_cli.problem.documents import MAX_DATA_BYTES, read_document
from simba_cli.problem.loader import load_problem as _read_problem
from simba_cli.problem.loader import unknown_key
from simba_cli.problem.model import MAX_SECONDS, PlannerOptions, planner_budget_problems
from simba_cli.problem.schema import problem_json_schema_text
from simba_cli.problem.summary import problem_summary

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_TERMINATED = 0, 1, 2, 130, 143
PlannerName = Literal[PLANNERS]
MAX_MC_RUNS, MAX_PLOT_RUNS = 10_000_000, 10_000

def _console(stderr: bool) -> Console:
    """Stdout or stderr (looked up when printing, so redirection works); piped output gets 120 columns
    (COLUMNS overrides) so tables stay readable in logs and files."""
    stream = sys.stderr if stderr else sys.stdout
    width = None if stream.isatty() or "COLUMNS" in os.environ else 120
    return Console(stderr=stderr, width=width)


out = _console(stderr=False)
err = _console(stderr=True)


class _State:
    debug = False
    terminated = False
    """Set by the SIGTERM handler, so that a SIGTERM another library turned into its own error still exits 143."""


class _WorkflowOrder(TyperGroup):
    """Lists the commands in the order a user meets them, not the order they are defined."""

    ORDER = ("validate", "info", "dfa", "plan", "steer", "check", "plot", "bench", "schema")

    def list_commands(self, ctx: typer.Context) -> list[str]:
        known = [name for name in self.ORDER if name in self.commands]
        return known + [name for name in self.commands if name not in known]


app = typer.Typer(
    name="simba",
    cls=_WorkflowOrder,
    help="Motion planning under motion and sensing uncertainty for LTLf tasks (Planning with SiMBA).\n\n"
         "Exit codes: 0 ok; 1 the job ran but did not succeed; 2 bad input; 130 interrupted; 143 terminated.",
    no_args_is_help=True,
    add_completion=False,
    context_settings={"help_option_names": ["-h", "--help"]},
    pretty_exceptions_enable=False,
    rich_markup_mode="rich",
)


def _version(value: bool) -> None:
    if value:
        out.print(f"simba {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="Print the version and exit."),
    debug: bool = typer.Option(False, "--debug", help="Show the full traceback on errors."),
) -> None:
    _State.debug = debug


def load_problem(path: Path):
    """The problem at `path`, read the same way by every command: the file model, the cross-field checks and
    every formula's syntax and propositions (a malformed formula is bad input even if it is not the one used)."""
    problem = _read_problem(path)
    check_formulas(problem)
    return problem


def _writable(path: Optional[Path], option: str) -> None:
    """Bad input (before any work starts) unless a file can be written at `path`; None and '-' pass."""
    if path is not None and str(path) != "-":
        check_writable(path, option)


def _distinct(inputs: dict[str, Optional[Path]], outputs: dict[str, Optional[Path]]) -> None:
    """Bad input when an output file is also an input file, or two outputs are one file (the second write would
    replace the first)."""
    def files(given: dict[str, Optional[Path]]) -> list[tuple[str, Path]]:
        return [(option, path.resolve()) for option, path in given.items()
                if path is not None and str(path) != "-" and (path.is_file() or not path.exists())]

    seen = {path: option for option, path in files(inputs)}
    for option, path in files(outputs):
        if path in seen:
            raise SpecError(f"is also given as {seen[path]}; give each output its own file", file=str(path),
                            field=option)
        seen[path] = option


@contextmanager
def _naming_the_problem(problem, field: str):
    """A PlanningError (the planner cannot run on this problem as asked) becomes bad input naming the file."""
    try:
        yield
    except PlanningError as exc:
        raise SpecError(str(exc), file=problem.path, field=field) from None


def _formula_field(problem, name: Optional[str], ltlf: Optional[str]) -> str:
    """Where the planned formula comes from, for error messages: --ltlf or formulas.NAME."""
    if ltlf is not None:
        return "--ltlf"
    return f"formulas.{name or problem.default_formula or next(iter(problem.formulas))}"


@app.command()
def validate(files: list[Path] = typer.Argument(..., help="Problem files (YAML or JSON).", show_default=False)
             ) -> None:
    """Check problem files: prints "ok" per file (with any notes about it) or each error with its file, field
    and reason.

    Example: simba validate problems/*.yaml
    """
    failed = 0
    for path in files:
        try:
            problem = load_problem(path)
        except (SpecError, FormulaError) as exc:
            failed += 1
            err.print(f"[red]error[/red] {escape(str(exc))}", highlight=False, markup=True, soft_wrap=True)
            continue
        out.print(f"ok  {path}", highlight=False)
        for note in problem_notes(problem):
            out.print(f"    note: {note}", highlight=False)
    if failed:
        raise typer.Exit(EXIT_BAD_INPUT)


@app.command()
def info(file: Path = typer.Argument(..., help="A problem file.", show_default=False),
         as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON.")) -> None:
    """Summarize a problem: dimensions, regions, propositions, formulas, gain, stability, noise map.

    Example: simba info problems/underwater.yaml
    """
    problem = load_problem(file)
    summary = problem_summary(problem)
    summary["notes"] = problem_notes(problem)
    summary["planner"] = resolve_options(problem, problem.planner).model_dump()
    summary["tightest_spread"] = tightest_spread(problem)
    inside = {atom.name for text in problem.formulas.values() for atom in atoms_of(parse(text)) if atom.inside}
    for prop in summary["propositions"]:
        prop["spread_limit"] = spread_limit(problem.regions[prop["region"]], prop["probability"])[1]
        prop["spread_enough"] = sufficient_spread(problem.regions[prop["region"]], prop["probability"])
        prop["needed_inside"] = prop["name"] in inside
    if as_json:
        out.print_json(json.dumps(summary))
        return
    dims = summary["dimensions"]
    out.print(f"[bold]{escape(summary['name'])}[/bold]  {escape(str(summary['file']))}")
    if summary["description"]:
        out.print(summary["description"], highlight=False)
    out.print(f"state n={dims['n']}, control m={dims['m']}, measurement p={dims['p']}, "
              f"workspace {dims['workspace']}D {summary['workspace']}, dt={summary['dt']:g} s", highlight=False)
    for note in summary["notes"]:
        out.print(f"note: {note}", highlight=False)
    ctrl = summary["controller"]
    out.print(f"controller K ({'from LQR weights' if ctrl['source'] == 'lqr' else 'given'}): "
              f"{np.round(np.asarray(ctrl['K']), 4).tolist()}", highlight=False)
    out.print(f"closed loop A - BK: spectral radius {ctrl['closed_loop_spectral_radius']:.4f} (stable); overshoot "
              f"{ctrl['fix_overshoot']:.3g} of a position offset past the nominal"
              + (" (found plans are run in simulation before they are returned)" if ctrl["execution_judged"] else ""),
              highlight=False)

    measure = "area" if dims["workspace"] == 2 else "volume"
    regions = Table("region", "kind", "pieces", measure, title="Regions", title_justify="left")
    for r in summary["regions"]:
        regions.add_row(r["name"], r["kind"], str(r["pieces"]), f"{r[measure]:g}")
    out.print(regions)

    props = Table("proposition", "region", "probability", "inside needs std <=", "std that suffices",
                  title="Propositions", title_justify="left")
    tightest = summary["tightest_spread"]
    for p in summary["propositions"]:
        never = " (no belief is that tight)" if tightest > p["spread_limit"] else ""
        needs = f"{p['spread_limit']:.3g}{never}" if p["needed_inside"] else "- (no formula needs it inside)"
        props.add_row(p["name"], p["region"], f"{p['probability']:g}", needs,
                      f"{p['spread_enough']:.3g}" if p["needed_inside"] else "-")
    out.print(props)
    out.print(f"no belief's position std gets below {tightest:.3g} in any direction (the start's, or the filter's "
              "with the map's smallest R everywhere)", highlight=False)

    noise_rule = summary["noise"]["rule"]
    rule = (f"gated: a region's R while the belief is in it with probability >= 1 - {summary['noise']['gate']:.4g}, "
            "the rest charged to later labels" if noise_rule == "gated"
            else "paper: the R of the first region containing the nominal mean")
    matrices = [entry["R"] for entry in summary["noise"]["regions"]] + [summary["noise"]["default"]]
    diagonal = all(np.count_nonzero(np.asarray(R) - np.diag(np.diag(R))) == 0 for R in matrices)
    noise = Table("where", "R (diagonal)" if diagonal else "R (rows)", title="Measurement noise R(x)",
                  title_justify="left")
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
    out.print(f"planner defaults: steer_lookahead {planner['steer_lookahead']:.3g}, max_steps {planner['max_steps']}, "
              f"guide_max_steps {planner['guide_max_steps']}, guide_radius {planner['guide_radius']:.3g}, time_limit "
              f"{planner['time_limit']:g} s (derived from the problem where the file leaves them out)", highlight=False)


def _fmt_vec(values: list[float]) -> str:
    return "[" + ", ".join(f"{v:g}" for v in values) + "]"


@app.command()
def schema(output: Path = typer.Option(Path("schemas/problem.schema.json"), "-o", "--output",
                                       help="Where to write the schema ('-' for stdout).")) -> None:
    """Write the problem file's JSON Schema (generated from the model, so it never drifts).

    Example: simba schema -o schemas/problem.schema.json
    """
    _writable(output, "--output")
    _json_path(output, "the schema", "--output", stdout=True)
    text = problem_json_schema_text()
    if str(output) == "-":
        sys.stdout.write(text)
        return
    atomic_write_text(output, text)
    out.print(f"wrote {output}", highlight=False)


@app.command()
def dfa(
    formula: str = typer.Argument(..., help="An LTLf formula, or with --problem the name of one of its formulas.",
                                  show_default=False),
    problem_file: Optional[Path] = typer.Option(
        None, "--problem", help="Build over this problem's realizable symbols, with adjacency pruning."),
    as_json: bool = typer.Option(False, "--json", help="Print JSON: propositions, states, initial, accepting, "
                                                       "sink, transitions with guards."),
    as_dot: bool = typer.Option(False, "--dot", help="Print Graphviz DOT (render with `dot -Tsvg`)."),
) -> None:
    """Translate an LTLf formula into its minimal complete DFA and print it.

    Examples: simba dfa "G !o & F a";  simba dfa phi5 --problem problems/underwater.yaml --json
    """
    if as_json and as_dot:
        raise SpecError("give --json or --dot, not both", field="--json")
    report = None
    if problem_file is not None:
        problem = load_problem(problem_file)
        if formula.isidentifier() and formula not in problem.formulas and formula not in problem.propositions \
                and formula not in ("true", "false"):
            close = difflib.get_close_matches(formula, [*problem.formulas, *problem.propositions], n=1)
            raise SpecError(f"{formula!r} is neither a formula of the problem (it defines "
                            f"{', '.join(problem.formulas)}) nor one of its propositions "
                            f"({', '.join(problem.propositions)})" + (f"; did you mean {close[0]!r}?" if close else ""),
                            file=problem.path, field="FORMULA")
        text = problem.formulas.get(formula, formula)
        automaton, report = problem_dfa(problem, text,
                                        field=f"formulas.{formula}" if formula in problem.formulas else "FORMULA")
    else:
        automaton = build_dfa(formula)
    if as_json:
        sys.stdout.write(json.dumps(dfa_to_json(automaton, report), indent=2) + "\n")
    elif as_dot:
        sys.stdout.write(dfa_to_dot(automaton))
    else:
        sys.stdout.write(dfa_to_text(automaton, report))


FilterNoise = Literal["true", "plan", "estimate", "nominal"]
NoiseRule = Literal["gated", "paper"]


def _read_json(path: Path, what: str) -> dict:
    doc, _ = read_document(path, what=what, limit=MAX_DATA_BYTES, json_only=True)
    if not isinstance(doc, dict):
        raise SpecError(f"the {what} must hold a JSON object, got {type(doc).__name__}", file=str(path))
    return doc


@app.command()
def check(
    problem_file: Path = typer.Argument(..., help="The problem file the plan was made for.", show_default=False),
    plan_file: Path = typer.Argument(..., help="A plan written by `simba plan -o` (JSON).", show_default=False),
    runs: int = typer.Option(0, "--monte-carlo", "-n", min=0, max=MAX_MC_RUNS,
                             help="Also execute the plan N times in simulation (true state, noisy "
                                  "measurements, Kalman filter, feedback controller); at most 10,000,000."),
    seed: int = typer.Option(0, "--seed", "-s", min=0, help="Seed of the Monte Carlo generator."),
    filter_noise: FilterNoise = typer.Option(
        "true", "--filter-noise",
        help="R the simulated filter uses: at the true state (what a real sensor reports; default); plan, the "
             "execution model of the gated rule's guarantee (a fix better than planned is degraded to the plan's "
             "R); at the estimate (the paper's eq. (5)); or nominal, the plan's R whatever was received."),
    as_json: bool = typer.Option(False, "--json", help="Print the report as JSON."),
) -> None:
    """Check a plan: re-propagate, relabel and run the DFA; optionally execute it by Monte Carlo.

    Exit 0 when the plan holds (and no claimed literal falls below its threshold in simulation), 1 when
    it does not, 2 on bad input (e.g. a plan made for another problem).

    Example: simba check problems/corridor.yaml out/plan.json --monte-carlo 10000
    """
    problem = load_problem(problem_file)
    plan = load_plan(plan_file, problem)
    report = check_plan(problem, plan)
    mc = monte_carlo(problem, plan, runs, np.random.default_rng(seed), filter_noise) if runs else None
    if as_json:
        doc = {"check": report.to_dict()}
        if mc is not None:
            doc["monte_carlo"] = mc.to_dict()
        sys.stdout.write(json.dumps(doc, indent=1) + "\n")
    else:
        _print_check(report, mc)
    if not report.ok or (mc is not None and not mc.ok):
        raise typer.Exit(EXIT_FAILED)


def _print_check(report, mc) -> None:
    style = "green" if report.ok else "bold red"
    out.print(f"[{style}]{report.summary}[/{style}]  (largest relative belief difference "
              f"{report.max_relative_error:.1e})", highlight=False)
    if report.differences:
        table = Table("step", "field", "what differs", title="Differences", title_justify="left")
        for d in report.differences:
            table.add_row(str(d.k), d.field, d.message)
        out.print(table)
    if mc is None:
        return
    filter_text = {"true": "R at the true state", "plan": "the plan's R, better fixes degraded",
                   "estimate": "R at the estimate", "nominal": "the plan's R"}[mc.filter_noise]
    table = Table("literal", "read", "step", "empirical", f"{mc.confidence:.0%} interval", "bound",
                  "threshold", title=f"Monte Carlo: {mc.runs} runs, filter noise {filter_text}",
                  title_justify="left")
    for c in mc.worst():
        mark = "bold red" if c.below_threshold and c.in_formula else ("yellow" if c.below_threshold else "")
        cells = [c.atom, "yes" if c.in_formula else "no", str(c.k), f"{c.probability:.4f}",
                 f"[{c.low:.4f}, {c.high:.4f}]", f"{c.bound:.4f}", f"{c.threshold:g}"]
        table.add_row(*(f"[{mark}]{x}[/{mark}]" if mark else x for x in cells))
    out.print(table)
    out.print("per literal its worst step; read: whether the formula's DFA reads it; bound: the plan's lower "
              "bound", highlight=False)
    out.print(f"runs whose own trace satisfies the formula: {mc.satisfaction:.4f} "
              f"[{mc.satisfied_low:.4f}, {mc.satisfied_high:.4f}] (the guarantee is per step, not joint)",
              highlight=False)
    for c in mc.violations:
        out.print(f"[bold red]VIOLATION step {c.k} {c.atom}: {c.probability:.4f} < {c.threshold:g} beyond "
                  f"sampling error (interval [{c.low:.4f}, {c.high:.4f}])[/bold red]", highlight=False)
    if mc.other_shortfalls:
        out.print(f"[yellow]{len(mc.other_shortfalls)} claimed literals the formula does not read fall below "
                  "their threshold[/yellow]", highlight=False)


@app.command()
def plot(
    problem_file: Path = typer.Argument(..., help="The problem file.", show_default=False),
    plan_file: Optional[Path] = typer.Argument(None, help="A plan to draw (JSON).", show_default=False),
    output: Optional[Path] = typer.Option(None, "-o", "--output",
                                          help="Figure file: .png, .svg or .pdf (default out/<problem>.png)."),
    tree: Optional[Path] = typer.Option(None, "--tree", help="Search trees written by `simba plan --tree`."),
    runs: int = typer.Option(0, "--monte-carlo", "-n", min=0, max=MAX_PLOT_RUNS,
                             help="Overlay N simulated executions (at most 10,000)."),
    seed: int = typer.Option(0, "--seed", "-s", min=0, help="Seed of the Monte Carlo generator."),
    view: Literal["auto", "top", "side"] = typer.Option(
        "auto", "--view", help="3D problems: top and side views side by side (auto), or one of them."),
) -> None:
    """Draw the workspace, regions by role, and a plan with its confidence ellipses (headless).

    Ellipses (the start's and the plan's) hold the position with the problem's largest proposition probability.

    To draw an automaton, use `simba dfa FORMULA --dot | dot -Tsvg`.

    Example: simba plot problems/underwater.yaml out/plan.json -o out/plan.png
    """
    # Imported here: matplotlib costs 0.3 s of start-up that no other command needs.
    from simba_cli.viz import plot_problem

    _writable(output, "--output")
    _distinct({"the problem file": problem_file, "the plan file": plan_file, "--tree": tree}, {"--output": output})
    problem = load_problem(problem_file)
    plan = load_plan(plan_file, problem) if plan_file is not None else None
    trees = check_trees(_read_json(tree, "tree file"), problem, str(tree)) if tree is not None else None
    paths = None
    if runs:
        if plan is None:
            raise SpecError("--monte-carlo needs a plan to execute", field="--monte-carlo")
        paths = monte_carlo(problem, plan, runs, np.random.default_rng(seed), keep_paths=runs).paths
    target = output if output is not None else Path("out") / f"{problem.name}.png"
    if output is None:
        _writable(target, "--output")
    written = plot_problem(problem, plan, tree=trees, monte_carlo_paths=paths, view=view, path=target)
    out.print(f"wrote {written}", highlight=False)


def _names(value: str | None, every: tuple[str, ...] | None, what: str) -> tuple[str, ...] | None:
    """A comma-separated list, or `all` (None: every one)."""
    if value is None or value.strip() == "all":
        return every
    names = tuple(x.strip() for x in value.split(",") if x.strip())
    if not names:
        raise SpecError(f"--{what} needs at least one name, or all", field=f"--{what}")
    return names


@app.command()
def bench(
    problems: list[Path] = typer.Argument(..., help="Problem files.", show_default=False),
    formulas: Optional[str] = typer.Option(None, "--formulas", help="Comma-separated formula names, or all "
                                                                    "(default: every formula of each problem)."),
    planners: str = typer.Option("all", "--planners", help=f"Comma-separated: {', '.join(PLANNERS)}, or all."),
    trials: int = typer.Option(10, "--trials", "-n", min=1, max=100_000,
                               help="Trials per problem, formula and planner (at most 100,000)."),
    time_limit: Optional[float] = typer.Option(None, "--time-limit", "-t",
                                               help="Seconds per trial, above 0 (default: each problem's "
                                                    "time_limit)."),
    max_iterations: Optional[int] = typer.Option(None, "--max-iterations", min=1,
                                                 help="Deterministic iteration budget per trial."),
    seed: int = typer.Option(0, "--seed", "-s", min=0, help="Bench seed; each trial's seed is spawned from it."),
    jobs: Optional[int] = typer.Option(None, "--jobs", "-j", min=1, max=1024,
                                       help="Worker processes (default: the number of cores)."),
    out_dir: Path = typer.Option(Path("bench"), "--out", "-o", help="Output folder: trials.csv, summary.json, "
                                                                    "summary.md."),
    resume: bool = typer.Option(False, "--resume", help="Keep the finished trials in --out and run the rest."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler",
                                            help="Send trials to a Dask cluster (tcp://HOST:PORT; needs the "
                                                 "dask extra)."),
    ompl_log: bool = typer.Option(False, "--ompl-log", help="Also write OMPL benchmark logs (Planner Arena)."),
    noise_rule: Optional[NoiseRule] = typer.Option(
        None, "--noise-rule", help="Belief model's noise rule for every problem (default: each problem's own)."),
    mc_runs: int = typer.Option(0, "--monte-carlo", min=0, max=MAX_MC_RUNS,
                                help="Execute each found plan N times on the realistic closed loop and add the "
                                     "fraction of runs whose trace satisfies the formula (a 'traces' column); at "
                                     "most 10,000,000."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar."),
) -> None:
    """Run many planner trials and print a success/time table like the paper's Table I.

    Failed trials count at the time limit in the mean (the paper's convention). An interrupted bench keeps
    every finished trial; run it again with --resume.

    Example: simba bench problems/underwater.yaml --formulas phi1,phi2 --trials 10 --time-limit 60
    """
    check_writable_dir(out_dir, "--out")
    _check_time_limit(time_limit, "--time-limit")
    config = BenchConfig(problems=tuple(problems), formulas=_names(formulas, None, "formulas"),
                         planners=_names(planners, PLANNERS, "planners"), trials=trials, time_limit=time_limit,
                         max_iterations=max_iterations, seed=seed, jobs=jobs, out=out_dir, resume=resume,
                         scheduler=scheduler, ompl_log=ompl_log, noise_rule=noise_rule, monte_carlo=mc_runs,
                         command=" ".join(["simba", *sys.argv[1:]]))
    if quiet or not err.is_terminal:
        summary = run_bench(config)
    else:
        with RichBenchProgress(err) as progress:
            summary = run_bench(config, progress)
    out.print(render_table(summary))
    out.print(f"wrote {summary.out / 'trials.csv'}, summary.json, summary.md", highlight=False)


def _json_path(output: Path | None, what: str, option: str, *, stdout: bool = False) -> None:
    """A JSON output must be named .json (or, where `stdout`, be -): a .csv or .yaml name would hold JSON."""
    if output is None or (stdout and str(output) == "-") or output.suffix.lower() == ".json":
        return
    raise SpecError(f"{what} is JSON: give a .json path{' or - for stdout' if stdout else ''}, not {output}",
                    field=option)


def _check_time_limit(seconds: float | None, option: str) -> None:
    """A time limit must be a number of seconds above 0 and at most MAX_SECONDS (one message for every bad value,
    nan included, which a range check of the option would call too large)."""
    if seconds is not None and not 0 < seconds <= MAX_SECONDS:
        raise SpecError(f"must be above 0 s and at most {MAX_SECONDS:g} s (got {seconds:g})", field=option)


def _planner_options(problem, settings: list[str]) -> PlannerOptions:
    """The problem's planner defaults with `--set key=value` overrides, validated by the model and against the
    limits that depend on the problem."""
    problem_options = problem.planner
    update = {}
    for item in settings:
        key, sep, value = item.partition("=")
        if not sep:
            raise SpecError(f"--set expects key=value, got {item!r}", field="--set")
        update[key.strip()] = value.strip()
    allowed = list(PlannerOptions.model_fields)
    unknown = [key for key in update if key not in allowed]
    if unknown:
        raise SpecError("invalid planner option", field="--set",
                        problems=[(f"--set {key}", unknown_key(key, allowed)) for key in unknown])
    try:
        options = PlannerOptions.model_validate({**problem_options.model_dump(), **update})
    except ValidationError as exc:
        raise SpecError("invalid planner option", field="--set", problems=[
            (" ".join(["--set", *(str(x) for x in e["loc"])]), e["msg"].removeprefix("Value error, "))
            for e in exc.errors(include_url=False)]) from None
    budget = planner_budget_problems(options, problem.system.n, problem.dim)
    if budget:
        raise SpecError("invalid planner option", field="--set",
                        problems=[(f"--set {option}", message) for option, message in budget])
    return options


class _LiveStatus:
    """Renders `PlanStatus` updates as one refreshing line on stderr (only on a terminal)."""

    def __init__(self, total: float | None):
        self.total = total
        self.live = Live(console=err, refresh_per_second=8, transient=True)

    def __enter__(self):
        self.live.__enter__()
        return self

    def __exit__(self, *exc):
        self.live.__exit__(*exc)

    def __call__(self, status: PlanStatus) -> None:
        limit = f"/{self.total:g}" if self.total else ""
        guide = "found" if status.guide_found else "searching"
        self.live.update(
            f"[bold]{status.planner}[/bold] {status.elapsed:6.1f}{limit} s  iteration {status.iteration}  "
            f"task plan {'-'.join(map(str, status.task_plan)) or '-'}  belief tree {status.belief_tree_size}  "
            f"guide tree {status.guide_tree_size} ({guide})  best distance {status.best_distance}")


@app.command("plan")
def plan_cmd(
    problem_file: Path = typer.Argument(..., help="The problem file.", show_default=False),
    formula: Optional[str] = typer.Option(None, "--formula", "-f", help="Name of a formula of the problem."),
    ltlf: Optional[str] = typer.Option(None, "--ltlf", help="An LTLf formula given inline instead."),
    planner: PlannerName = typer.Option("sba-simba", "--planner", "-p",
                                        help="Which planner (the rows of the paper's Table I)."),
    time_limit: Optional[float] = typer.Option(None, "--time-limit", "-t",
                                               help="Overall seconds, above 0 (default: the problem's "
                                                    "planner.time_limit)."),
    max_iterations: Optional[int] = typer.Option(
        None, "--max-iterations", min=1,
        help="Deterministic budget: with --seed, a run is bit-for-bit reproducible (layers get expansion "
             "budgets instead of time bounds)."),
    seed: int = typer.Option(0, "--seed", "-s", min=0, help="Seed of the run's numpy Generator."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="Write the plan here ('-' for stdout)."),
    fmt: Literal["json", "csv"] = typer.Option("json", "--format", help="Plan format."),
    tree: Optional[Path] = typer.Option(None, "--tree", help="Also write the search trees (JSON) for plotting."),
    settings: list[str] = typer.Option([], "--set", metavar="KEY=VALUE",
                                       help="Override a planner option (see `simba schema`), repeatable."),
    write_partial: bool = typer.Option(False, "--write-partial",
                                       help="If no plan is found, write the best partial branch (marked as "
                                            "not satisfying)."),
    noise_rule: Optional[NoiseRule] = typer.Option(
        None, "--noise-rule", help="Belief model's noise rule (default: the problem's measurement_noise.rule): "
                                   "gated, whose plans hold when the robot runs them, or paper (eq. (5))."),
    as_json: bool = typer.Option(False, "--json", help="Print the run's summary as JSON (with the failure "
                                                       "report when no plan is found) instead of the text."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No live status and no summary."),
) -> None:
    """Plan: find nominal controls whose belief trajectory provably satisfies the LTLf task.

    The plan is re-checked independently before it is written (re-propagated belief, relabelled, DFA run).
    Exit 0 with a plan, 1 when none was found within the limits, 2 on bad input.

    Example: simba plan problems/underwater.yaml --formula phi2 -o out/plan.json
    """
    _writable(output, "--output")
    _writable(tree, "--tree")
    _distinct({"the problem file": problem_file}, {"--output": output, "--tree": tree})
    _check_time_limit(time_limit, "--time-limit")
    problem = load_problem(problem_file).with_noise_rule(noise_rule)
    if formula is not None and ltlf is not None:
        raise SpecError("give --formula or --ltlf, not both", field="--formula")
    text = ltlf if ltlf is not None else problem.formula(formula)
    if as_json and output is not None and str(output) == "-":
        raise SpecError("--json prints the summary on stdout: write the plan to a file with -o", field="--json")
    options = _planner_options(problem, settings)
    impossible = unsatisfiable(problem, text, field=_formula_field(problem, formula, ltlf))
    if impossible:
        if as_json:
            sys.stdout.write(json.dumps({"success": False, "reason": impossible, "stop": "no_task_plan",
                                         "report": None}, indent=1) + "\n")
        else:
            (err if quiet or (output is not None and str(output) == "-") else out).print(
                f"no plan: {impossible}", highlight=False)
        raise typer.Exit(EXIT_FAILED)
    show_live = not quiet and not as_json and err.is_terminal
    limit = time_limit if time_limit is not None else (None if max_iterations else options.time_limit)
    live = _LiveStatus(limit) if show_live else None
    with _naming_the_problem(problem, f"--planner {planner}"):
        if live is not None:
            with live:
                result = run_plan(problem, text, planner=planner, options=options, seed=seed,
                                  max_iterations=max_iterations, time_limit=time_limit, progress=live)
        else:
            result = run_plan(problem, text, planner=planner, options=options, seed=seed,
                              max_iterations=max_iterations, time_limit=time_limit)
    to_stdout = output is not None and str(output) == "-"
    say = err if to_stdout else out
    if output is not None and (result.success or (write_partial and result.has_steps)):
        document = plan_text(result, problem, fmt)
        if to_stdout:
            sys.stdout.write(document)
        else:
            atomic_write_text(output, document)
    if tree is not None:
        atomic_write_text(tree, json.dumps(tree_document(result, problem)) + "\n")
    if as_json:
        sys.stdout.write(json.dumps(run_summary(result), indent=1) + "\n")
    elif not quiet:
        steps = len(result.nominal_states) if result.has_steps else 0
        head = "plan found" if result.success else f"no plan: {result.reason}"
        say.print(f"{head}  ({planner}, {result.noise_rule} noise rule, seed {seed}, {result.time_s:.2f} s, "
                  f"{result.iterations} iterations, "
                  f"belief tree {result.belief_tree_size}, guide tree {result.guide_tree_size}"
                  + (f", {steps - 1} steps" if result.success else "") + ")", highlight=False)
        if result.report is not None:
            say.print(f"  {result.report.text}", highlight=False, soft_wrap=True)
        if output is not None and not to_stdout and (result.success or (write_partial and result.has_steps)):
            say.print(f"wrote {output}" + ("" if result.success else " (partial: does not satisfy the task)"),
                      highlight=False)
        if tree is not None:
            say.print(f"wrote {tree} (search trees)", highlight=False)
    if not result.success:
        if quiet:
            err.print(f"no plan: {result.reason}" + (f"; {result.report.text}" if result.report else ""),
                      highlight=False, soft_wrap=True)
        raise typer.Exit(EXIT_FAILED)


def _waypoint(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",")]
    except ValueError:
        raise SpecError(f"a waypoint is comma-separated coordinates such as 12.5,40, got {text!r}",
                        field="--via") from None


@app.command("steer")
def steer_cmd(
    problem_file: Path = typer.Argument(..., help="The problem file.", show_default=False),
    via: list[str] = typer.Option(..., "--via", metavar="X,Y[,Z]",
                                  help="A waypoint in workspace coordinates; repeat it, in order.", show_default=False),
    formula: Optional[str] = typer.Option(None, "--formula", "-f", help="Name of a formula of the problem."),
    ltlf: Optional[str] = typer.Option(None, "--ltlf", help="An LTLf formula given inline instead."),
    output: Optional[Path] = typer.Option(None, "-o", "--output",
                                          help="Write the plan here, also when it fails (then marked partial)."),
    hold: int = typer.Option(0, "--hold", min=0, max=MAX_PLAN_STEPS,
                             help="Extra steps toward the last waypoint at the end (at most 100,000)."),
    tolerance: Optional[float] = typer.Option(None, "--tolerance", min=0.0,
                                              help="Distance at which a waypoint counts as reached and steering "
                                                   "turns to the next (default: the position's one-step reach); "
                                                   "give less to pass through a small box on the way."),
    noise_rule: Optional[NoiseRule] = typer.Option(None, "--noise-rule",
                                                   help="Belief model's noise rule (default: the problem's)."),
) -> None:
    """Steer through waypoints with the planner's steering law and verify the plan exactly as `simba plan` does.

    Is the problem feasible at all, and where does it break? Exit 0 when the plan satisfies the formula, 1 with
    the first failing step and the literal it needed, 2 on bad input.

    Example: simba steer problems/corridor.yaml --via 5,5 --via 10,10 --via 17,10 -o out/steered.json
    """
    _writable(output, "--output")
    _json_path(output, "the plan", "--output")
    _distinct({"the problem file": problem_file}, {"--output": output})
    problem = load_problem(problem_file).with_noise_rule(noise_rule)
    if formula is not None and ltlf is not None:
        raise SpecError("give --formula or --ltlf, not both", field="--formula")
    text = ltlf if ltlf is not None else problem.formula(formula)
    impossible = unsatisfiable(problem, text, field=_formula_field(problem, formula, ltlf))
    if impossible:
        out.print(f"[bold red]plan fails[/bold red]: {escape(impossible)}", highlight=False)
        raise typer.Exit(EXIT_FAILED)
    with _naming_the_problem(problem, "--via"):
        result = steer_plan(problem, text, [_waypoint(w) for w in via], tolerance=tolerance, hold=hold)
    if output is not None:
        atomic_write_text(output, plan_text(result, problem, "json"))
    steps = len(result.nominal_controls)
    through = f"through {len(via)} waypoint{'s' if len(via) != 1 else ''}"
    if result.success:
        out.print(f"[green]plan holds[/green]: {steps} steps {through}, the DFA accepts in state "
                  f"{result.dfa_states[-1]}, risk {result.verification.risk[-1]:.3g} ({result.noise_rule} noise rule)",
                  highlight=False)
    else:
        out.print(f"[bold red]plan fails[/bold red] ({steps} steps {through}): {escape(result.reason)}",
                  highlight=False, soft_wrap=True)
    if output is not None:
        out.print(f"wrote {output}" + ("" if result.success else " (partial: does not satisfy the task)"),
                  highlight=False)
    if not result.success:
        raise typer.Exit(EXIT_FAILED)


def main(argv: Optional[list[str]] = None) -> int:
    """Console-script entry point: run the app and map errors to messages and exit codes.

    Typer runs in standalone mode, so its own usage errors (an unknown command or option, a bad value) are
    printed by typer and exit 2 whatever its version; our typed errors come out of the command and are
    turned into one message here. SIGTERM raises `Terminated`, handled as Ctrl-C is (every output is
    written atomically, so nothing is half-written) but exiting 143. `--debug` may follow the command too."""
    _State.debug = False
    _State.terminated = False
    previous = _on_sigterm()
    args = list(sys.argv[1:] if argv is None else argv)
    if "--debug" in args[1:]:        # `simba plan FILE --debug` as well as `simba --debug plan FILE`
        args = ["--debug", *(a for a in args if a != "--debug")]
    try:
        app(args=args, prog_name="simba")
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (EXIT_OK if exc.code is None else EXIT_BAD_INPUT)
        stop = _interrupt_of(exc) if code == EXIT_INTERRUPTED else None
        return code if stop is None else _stopped(stop)
    except KeyboardInterrupt as exc:
        return _stopped(exc)
    except (SpecError, FormulaError) as exc:
        _report(exc)
        return EXIT_BAD_INPUT
    except CheckError as exc:
        _report(exc)
        return EXIT_FAILED
    except SimbaError as exc:
        _report(exc)
        return EXIT_BAD_INPUT
    except Exception as exc:
        # numpy can turn an exception raised inside one of its calls into its own (a SIGTERM during np.unique
        # on structured arrays became "TypeError: Cannot compare structured arrays"): a signal still ends the
        # run as a signal; anything else is a bug and keeps its traceback.
        stop = _interrupt_of(exc) or (Terminated("SIGTERM") if _State.terminated else None)
        if stop is None:
            raise
        return _stopped(stop)
    finally:
        if previous is not _NOT_INSTALLED:
            signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)
    return EXIT_OK


_NOT_INSTALLED = object()


def _on_sigterm():
    """Make SIGTERM raise `Terminated` (main thread only); returns the handler to restore (None: one installed
    outside Python), or _NOT_INSTALLED."""
    if threading.current_thread() is not threading.main_thread():
        return _NOT_INSTALLED

    def terminate(signum, frame):
        _State.terminated = True
        raise Terminated("SIGTERM")

    return signal.signal(signal.SIGTERM, terminate)


def _interrupt_of(exc: BaseException) -> BaseException | None:
    """The KeyboardInterrupt behind typer's Exit(130), if that is what it is."""
    seen = 0
    while exc is not None and seen < 8:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        exc = exc.__cause__ or exc.__context__
        seen += 1
    return None


def _stopped(exc: BaseException) -> int:
    """'interrupted' and 130 for Ctrl-C; 'terminated' and 143 for SIGTERM (ours, or the bench's, which raises a
    KeyboardInterrupt naming it)."""
    terminated = isinstance(exc, Terminated) or "SIGTERM" in str(exc)
    if _State.debug:
        traceback.print_exception(exc)
    err.print("terminated" if terminated else "interrupted", highlight=False)
    return EXIT_TERMINATED if terminated else EXIT_INTERRUPTED


def _report(exc: BaseException) -> None:
    if _State.debug:
        traceback.print_exception(exc)
    err.print(f"error: {exc}", highlight=False, markup=False, soft_wrap=True)


def run() -> None:
    """The `simba` console script."""
    sys.exit(main())


if __name__ == "__main__":
    run()
