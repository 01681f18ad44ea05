"""The `simba` command line: parse flags, call the library, print. No algorithm and no rule of the library lives
here; how a run ends (exit codes, signals, error messages) is `exits.py`'s.
"""

from __future__ import annotations

import json
import sys
from contextlib import nullcontext
from pathlib import Path
from typing import Literal, Optional

import numpy as np
import typer
from rich.markup import escape
from typer.core import TyperGroup

from simba_cli import __version__
from simba_cli.arguments import (
    check_time_limit,
    distinct,
    json_path,
    naming_the_problem,
    planner_settings,
    read_json,
    selection,
    task,
    waypoint,
    writable,
)
from simba_cli.bench import BenchConfig, render_table, run_bench
from simba_cli.bench.progress import RichBenchProgress
from simba_cli.check import check_plan, mission_text, monte_carlo
from simba_cli.errors import FormulaError, SpecError
from simba_cli.exits import EXIT_BAD_INPUT, EXIT_FAILED, Session, console, err, run_app
from simba_cli.io.files import atomic_write_text, check_writable_dir
from simba_cli.io.plan import MAX_PLAN_STEPS, check_trees, load_plan, plan_text, run_summary, tree_document
from simba_cli.logic import build_dfa, dfa_to_dot, dfa_to_json, dfa_to_text, problem_dfa, problem_notes, read_problem
from simba_cli.planning import PLANNERS
from simba_cli.planning import plan as run_plan
from simba_cli.planning.info import problem_info
from simba_cli.planning.waypoints import steer_plan
from simba_cli.problem.schema import problem_json_schema_text
from simba_cli.render import LiveStatus, show_check, show_info, show_plan

PlannerName = Literal[PLANNERS]  # type: ignore[valid-type]  # typer reads the choices of a Literal built at run time
MAX_MC_RUNS, MAX_PLOT_RUNS = 10_000_000, 10_000

out = console(stderr=False)


class _WorkflowOrder(TyperGroup):
    """Lists the commands in the order a user meets them, not the order they are defined."""

    ORDER = ("validate", "info", "dfa", "plan", "steer", "check", "plot", "bench", "schema")

    # TyperGroup names the Context of typer's private vendored click; typer passes its own subclass, typer.Context
    def list_commands(self, _ctx: typer.Context) -> list[str]:  # type: ignore[override]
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
    _show_version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
    debug: bool = typer.Option(False, "--debug", help="Show the full traceback on errors."),
) -> None:
    Session.debug = debug


@app.command()
def validate(files: list[Path] = typer.Argument(..., help="Problem files (YAML or JSON).", show_default=False)) -> None:
    """Check problem files: prints "ok" per file (with any notes about it) or each error with its file, field
    and reason.

    Example: simba validate problems/*.yaml
    """
    failed = 0
    for path in files:
        try:
            problem = read_problem(path)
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
def info(
    file: Path = typer.Argument(..., help="A problem file.", show_default=False),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
) -> None:
    """Summarize a problem: dimensions, regions, propositions, formulas, gain, stability, noise map.

    Example: simba info problems/underwater.yaml
    """
    summary = problem_info(read_problem(file))
    if as_json:
        out.print_json(json.dumps(summary))
        return
    show_info(out, summary)


@app.command()
def schema(
    output: Path = typer.Option(
        Path("schemas/problem.schema.json"), "-o", "--output", help="Where to write the schema ('-' for stdout)."
    ),
) -> None:
    """Write the problem file's JSON Schema (generated from the model, so it never drifts).

    Example: simba schema -o schemas/problem.schema.json
    """
    writable(output, "--output")
    json_path(output, "the schema", "--output", stdout=True)
    text = problem_json_schema_text()
    if str(output) == "-":
        sys.stdout.write(text)
        return
    atomic_write_text(output, text)
    out.print(f"wrote {output}", highlight=False)


@app.command()
def dfa(
    formula: str = typer.Argument(
        ..., help="An LTLf formula, or with --problem the name of one of its formulas.", show_default=False
    ),
    problem_file: Optional[Path] = typer.Option(
        None, "--problem", help="Build over this problem's realizable symbols, with adjacency pruning."
    ),
    as_json: bool = typer.Option(
        False, "--json", help="Print JSON: propositions, states, initial, accepting, sink, transitions with guards."
    ),
    as_dot: bool = typer.Option(False, "--dot", help="Print Graphviz DOT (render with `dot -Tsvg`)."),
) -> None:
    """Translate an LTLf formula into its minimal complete DFA and print it.

    Examples: simba dfa "G !o & F a";  simba dfa phi5 --problem problems/underwater.yaml --json
    """
    if as_json and as_dot:
        raise SpecError("give --json or --dot, not both", field="--json")
    report = None
    if problem_file is not None:
        problem = read_problem(problem_file)
        text, name = problem.formula_or_text(formula, "FORMULA")
        automaton, report = problem_dfa(problem, text, field="FORMULA" if name is None else f"formulas.{name}")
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
Cost = Literal["steps", "length", "effort", "risk"]


@app.command()
def check(
    problem_file: Path = typer.Argument(..., help="The problem file the plan was made for.", show_default=False),
    plan_file: Path = typer.Argument(..., help="A plan written by `simba plan -o` (JSON).", show_default=False),
    runs: int = typer.Option(
        0,
        "--monte-carlo",
        "-n",
        min=0,
        max=MAX_MC_RUNS,
        help="Also execute the plan N times in simulation (true state, noisy "
        "measurements, Kalman filter, feedback controller); at most 10,000,000.",
    ),
    seed: int = typer.Option(0, "--seed", "-s", min=0, help="Seed of the Monte Carlo generator."),
    filter_noise: FilterNoise = typer.Option(
        "true",
        "--filter-noise",
        help="R the simulated filter uses: at the true state (what a real sensor reports; default); plan, the "
        "execution model of the gated rule's guarantee (a fix better than planned is degraded to the plan's "
        "R); at the estimate (the paper's eq. (5)); or nominal, the plan's R whatever was received.",
    ),
    as_json: bool = typer.Option(False, "--json", help="Print the report as JSON."),
) -> None:
    """Check a plan: re-propagate, relabel and run the DFA; optionally execute it by Monte Carlo.

    Exit 0 when the plan holds (and no claimed literal falls below its threshold in simulation), 1 when
    it does not, 2 on bad input (e.g. a plan made for another problem).

    Example: simba check problems/corridor.yaml out/plan.json --monte-carlo 10000
    """
    problem = read_problem(problem_file)
    plan = load_plan(plan_file, problem)
    report = check_plan(problem, plan)
    mc = monte_carlo(problem, plan, runs, np.random.default_rng(seed), filter_noise) if runs else None
    if as_json:
        doc = {"check": report.to_dict()}
        if mc is not None:
            doc["monte_carlo"] = mc.to_dict()
        sys.stdout.write(json.dumps(doc, indent=1) + "\n")
    else:
        show_check(out, report, mc)
    if not report.ok or (mc is not None and not mc.ok):
        raise typer.Exit(EXIT_FAILED)


@app.command()
def plot(
    problem_file: Path = typer.Argument(..., help="The problem file.", show_default=False),
    plan_file: Optional[Path] = typer.Argument(None, help="A plan to draw (JSON).", show_default=False),
    output: Optional[Path] = typer.Option(
        None, "-o", "--output", help="Figure file: .png, .svg or .pdf (default out/<problem>.png)."
    ),
    tree: Optional[Path] = typer.Option(None, "--tree", help="Search trees written by `simba plan --tree`."),
    runs: int = typer.Option(
        0, "--monte-carlo", "-n", min=0, max=MAX_PLOT_RUNS, help="Overlay N simulated executions (at most 10,000)."
    ),
    seed: int = typer.Option(0, "--seed", "-s", min=0, help="Seed of the Monte Carlo generator."),
    view: Literal["auto", "top", "side"] = typer.Option(
        "auto", "--view", help="3D problems: top and side views side by side (auto), or one of them."
    ),
) -> None:
    """Draw the workspace, regions by role, and a plan with its confidence ellipses (headless).

    Ellipses (the start's and the plan's) hold the position with the problem's largest proposition probability.
    A plan improved with `simba plan --optimize` shows its first plan too, dashed.

    To draw an automaton, use `simba dfa FORMULA --dot | dot -Tsvg`.

    Example: simba plot problems/underwater.yaml out/plan.json -o out/plan.png
    """
    # Imported here: matplotlib costs 0.3 s of start-up that no other command needs.
    from simba_cli.viz import plot_problem

    writable(output, "--output")
    distinct({"the problem file": problem_file, "the plan file": plan_file, "--tree": tree}, {"--output": output})
    problem = read_problem(problem_file)
    plan = load_plan(plan_file, problem) if plan_file is not None else None
    trees = check_trees(read_json(tree, "tree file"), problem, str(tree)) if tree is not None else None
    paths, satisfaction = None, None
    if runs:
        if plan is None:
            raise SpecError("--monte-carlo needs a plan to execute", field="--monte-carlo")
        report = monte_carlo(problem, plan, runs, np.random.default_rng(seed), keep_paths=runs)
        paths, satisfaction = report.paths, (report.satisfaction, *report.satisfied_interval)
    target = output if output is not None else Path("out") / f"{problem.name}.png"
    if output is None:
        writable(target, "--output")
    written = plot_problem(
        problem, plan, tree=trees, monte_carlo_paths=paths, view=view, path=target, satisfaction=satisfaction
    )
    out.print(f"wrote {written}", highlight=False)


@app.command()
def bench(
    problems: list[Path] = typer.Argument(..., help="Problem files.", show_default=False),
    formulas: Optional[str] = typer.Option(
        None, "--formulas", help="Comma-separated formula names, or all (default: every formula of each problem)."
    ),
    planners: str = typer.Option("all", "--planners", help=f"Comma-separated: {', '.join(PLANNERS)}, or all."),
    trials: int = typer.Option(
        10, "--trials", "-n", min=1, max=100_000, help="Trials per problem, formula and planner (at most 100,000)."
    ),
    time_limit: Optional[float] = typer.Option(
        None, "--time-limit", "-t", help="Seconds per trial, above 0 (default: each problem's time_limit)."
    ),
    max_iterations: Optional[int] = typer.Option(
        None, "--max-iterations", min=1, help="Deterministic iteration budget per trial."
    ),
    seed: int = typer.Option(0, "--seed", "-s", min=0, help="Bench seed; each trial's seed is spawned from it."),
    jobs: Optional[int] = typer.Option(
        None, "--jobs", "-j", min=1, max=1024, help="Worker processes (default: the number of cores)."
    ),
    out_dir: Path = typer.Option(
        Path("bench"), "--out", "-o", help="Output folder: trials.csv, summary.json, summary.md."
    ),
    resume: bool = typer.Option(False, "--resume", help="Keep the finished trials in --out and run the rest."),
    scheduler: Optional[str] = typer.Option(
        None, "--scheduler", help="Send trials to a Dask cluster (tcp://HOST:PORT; needs the dask extra)."
    ),
    ompl_log: bool = typer.Option(False, "--ompl-log", help="Also write OMPL benchmark logs (Planner Arena)."),
    noise_rule: Optional[NoiseRule] = typer.Option(
        None, "--noise-rule", help="Belief model's noise rule for every problem (default: each problem's own)."
    ),
    mc_runs: int = typer.Option(
        0,
        "--monte-carlo",
        min=0,
        max=MAX_MC_RUNS,
        help="Execute each found plan N times on the realistic closed loop and add the "
        "fraction of runs whose trace satisfies the formula (a 'traces' column); at "
        "most 10,000,000.",
    ),
    mission: Optional[float] = typer.Option(
        None,
        "--mission",
        metavar="P",
        help="Plan every trial for a certified mission bound of at least P, as simba plan --mission "
        "(default: each problem's mission_probability); a trial that ends without reaching it fails.",
    ),
    optimize: bool = typer.Option(
        False,
        "--optimize",
        help="Improve every found plan until the time limit, as simba plan --optimize; the table gains the mean "
        "first and final cost, and --ompl-log the best cost over time.",
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar."),
) -> None:
    """Run many planner trials and print a success/time table like the paper's Table I.

    Failed trials count at the time limit in the mean (the paper's convention). An interrupted bench keeps
    every finished trial; run it again with --resume.

    Example: simba bench problems/underwater.yaml --formulas phi1,phi2 --trials 10 --time-limit 60
    """
    check_writable_dir(out_dir, "--out")
    check_time_limit(time_limit, "--time-limit")
    config = BenchConfig(
        problems=tuple(problems),
        formulas=selection(formulas, None, "formulas"),
        planners=selection(planners, PLANNERS, "planners"),
        trials=trials,
        time_limit=time_limit,
        max_iterations=max_iterations,
        seed=seed,
        jobs=jobs,
        out=out_dir,
        resume=resume,
        scheduler=scheduler,
        ompl_log=ompl_log,
        noise_rule=noise_rule,
        monte_carlo=mc_runs,
        mission=mission,
        optimize=optimize,
        command=" ".join(["simba", *sys.argv[1:]]),
    )
    if quiet or not err.is_terminal:
        summary = run_bench(config)
    else:
        with RichBenchProgress(err) as progress:
            summary = run_bench(config, progress)
    out.print(render_table(summary))
    out.print(f"wrote {summary.out / 'trials.csv'}, summary.json, summary.md", highlight=False)


@app.command("plan")
def plan_cmd(
    problem_file: Path = typer.Argument(..., help="The problem file.", show_default=False),
    formula: Optional[str] = typer.Option(None, "--formula", "-f", help="Name of a formula of the problem."),
    ltlf: Optional[str] = typer.Option(None, "--ltlf", help="An LTLf formula given inline instead."),
    planner: PlannerName = typer.Option(
        "sba-simba", "--planner", "-p", help="Which planner (the rows of the paper's Table I)."
    ),
    time_limit: Optional[float] = typer.Option(
        None, "--time-limit", "-t", help="Overall seconds, above 0 (default: the problem's planner.time_limit)."
    ),
    max_iterations: Optional[int] = typer.Option(
        None,
        "--max-iterations",
        min=1,
        help="Deterministic budget: with --seed, a run is bit-for-bit reproducible (layers get expansion "
        "budgets instead of time bounds).",
    ),
    seed: int = typer.Option(0, "--seed", "-s", min=0, help="Seed of the run's numpy Generator."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="Write the plan here ('-' for stdout)."),
    fmt: Literal["json", "csv"] = typer.Option("json", "--format", help="Plan format."),
    tree: Optional[Path] = typer.Option(None, "--tree", help="Also write the search trees (JSON) for plotting."),
    settings: list[str] = typer.Option(
        [], "--set", metavar="KEY=VALUE", help="Override a planner option (see `simba schema`), repeatable."
    ),
    write_partial: bool = typer.Option(
        False, "--write-partial", help="If no plan is found, write the best partial branch (marked as not satisfying)."
    ),
    noise_rule: Optional[NoiseRule] = typer.Option(
        None,
        "--noise-rule",
        help="Belief model's noise rule (default: the problem's measurement_noise.rule): "
        "gated, whose plans hold when the robot runs them, or paper (eq. (5)).",
    ),
    as_json: bool = typer.Option(
        False,
        "--json",
        help="Print the run's summary as JSON (with the failure report when no plan is found) instead of the text.",
    ),
    mission: Optional[float] = typer.Option(
        None,
        "--mission",
        metavar="P",
        help="Return only a plan whose certified chance that the whole run satisfies the formula is at least P, "
        "in (0, 1) (default: the problem's mission_probability; docs/mission.md). The search tightens the "
        "thresholds and runs again while the bound falls short; exit 1 with the best bound if none reaches P.",
    ),
    optimize: Optional[bool] = typer.Option(
        None,
        "--optimize/--first",
        help="After the first plan, keep improving it until the time limit (or --optimize-time), each cheaper plan "
        "re-checked as the first (docs/optimize.md); --first returns the first plan found (the default, unless "
        "the problem's planner.optimize is true).",
    ),
    optimize_time: Optional[float] = typer.Option(
        None, "--optimize-time", metavar="S", help="With --optimize: seconds of improvement after the first plan."
    ),
    cost: Optional[Cost] = typer.Option(
        None,
        "--cost",
        help="What --optimize lowers: steps (duration, default), length (path), effort (sum of squared "
        "controls) or risk; the plan's cost is printed and stored either way.",
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No live status and no summary."),
) -> None:
    """Plan: find nominal controls whose belief trajectory provably satisfies the LTLf task.

    The plan is re-checked independently before it is written (re-propagated belief, relabelled, DFA run).
    Exit 0 with a plan, 1 when none was found within the limits, 2 on bad input.

    Example: simba plan problems/underwater.yaml --formula phi2 -o out/plan.json
    """
    writable(output, "--output")
    writable(tree, "--tree")
    distinct({"the problem file": problem_file}, {"--output": output, "--tree": tree})
    check_time_limit(time_limit, "--time-limit")
    problem = read_problem(problem_file).with_noise_rule(noise_rule)
    text, field = task(problem, formula, ltlf)
    if as_json and output is not None and str(output) == "-":
        raise SpecError("--json prints the summary on stdout: write the plan to a file with -o", field="--json")
    flags = {"optimize": optimize, "optimize_time": optimize_time, "cost": cost}
    options = planner_settings(problem, settings, flags)
    live = LiveStatus(err) if not quiet and not as_json and err.is_terminal else None
    with naming_the_problem(problem, f"--planner {planner}"), live if live is not None else nullcontext():
        result = run_plan(
            problem,
            text,
            planner=planner,
            options=options,
            seed=seed,
            max_iterations=max_iterations,
            time_limit=time_limit,
            progress=live,
            field=field,
            mission=mission,
        )
    to_stdout = output is not None and str(output) == "-"
    say = err if to_stdout else out
    if result.unsatisfiable:
        if as_json:
            sys.stdout.write(
                json.dumps(
                    {"success": False, "reason": result.reason, "stop": result.stop.value, "report": None}, indent=1
                )
                + "\n"
            )
        else:
            (err if quiet else say).print(f"no plan: {result.reason}", highlight=False)
        raise typer.Exit(EXIT_FAILED)
    written = output is not None and result.written(write_partial)
    if written:
        document = plan_text(result, problem, fmt)
        if to_stdout:
            sys.stdout.write(document)
        else:
            assert output is not None, "written only where there is an output"
            atomic_write_text(output, document)
    if tree is not None:
        atomic_write_text(tree, json.dumps(tree_document(result, problem)) + "\n")
    if as_json:
        sys.stdout.write(json.dumps(run_summary(result), indent=1) + "\n")
    elif not quiet:
        show_plan(say, result, seed, output if written and not to_stdout else None, tree)
    if not result.success:
        if quiet:
            err.print(
                f"no plan: {result.reason}" + (f"; {result.report.text}" if result.report else ""),
                highlight=False,
                soft_wrap=True,
            )
        raise typer.Exit(EXIT_FAILED)


@app.command("steer")
def steer_cmd(
    problem_file: Path = typer.Argument(..., help="The problem file.", show_default=False),
    via: list[str] = typer.Option(
        ...,
        "--via",
        metavar="X,Y[,Z][@STEPS]",
        help="A waypoint in workspace coordinates; repeat it, in order. With @STEPS the plan stays there for "
        "STEPS more steps after reaching it (e.g. at a beacon, to take its measurements) before the next leg.",
        show_default=False,
    ),
    formula: Optional[str] = typer.Option(None, "--formula", "-f", help="Name of a formula of the problem."),
    ltlf: Optional[str] = typer.Option(None, "--ltlf", help="An LTLf formula given inline instead."),
    output: Optional[Path] = typer.Option(
        None, "-o", "--output", help="Write the plan here, also when it fails (then marked partial)."
    ),
    hold: int = typer.Option(
        0,
        "--hold",
        min=0,
        max=MAX_PLAN_STEPS,
        help="Extra steps toward the last waypoint at the end (at most 100,000): the same as @STEPS on the "
        "last waypoint, and added to it where both are given.",
    ),
    tolerance: Optional[float] = typer.Option(
        None,
        "--tolerance",
        min=0.0,
        help="Distance at which a waypoint counts as reached and steering "
        "turns to the next (default: the position's one-step reach); "
        "give less to pass through a small box on the way.",
    ),
    noise_rule: Optional[NoiseRule] = typer.Option(
        None, "--noise-rule", help="Belief model's noise rule (default: the problem's)."
    ),
) -> None:
    """Steer through waypoints with the planner's steering law and verify the plan exactly as `simba plan` does.

    Is the problem feasible at all, and where does it break? Exit 0 when the plan satisfies the formula, 1 with
    the first failing step and the literal it needed, 2 on bad input.

    A waypoint written X,Y@STEPS is held for STEPS more steps once reached, e.g. to localize at a beacon before
    going on; --hold N adds N such steps at the last waypoint.

    Examples: simba steer problems/corridor.yaml --via 5,5 --via 10,10 --via 17,10 -o out/steered.json;
    simba steer problems/corridor.yaml --via 4,4@10 --via 10,10 --via 17,10 (10 steps at the beacon first)
    """
    writable(output, "--output")
    json_path(output, "the plan", "--output")
    distinct({"the problem file": problem_file}, {"--output": output})
    problem = read_problem(problem_file).with_noise_rule(noise_rule)
    text, field = task(problem, formula, ltlf)
    with naming_the_problem(problem, "--via"):
        parsed = [waypoint(w) for w in via]
        points, dwell = [point for point, _ in parsed], [steps for _, steps in parsed]
        result = steer_plan(problem, text, points, tolerance=tolerance, hold=hold, dwell=dwell, field=field)
    if result.unsatisfiable:
        out.print(f"[bold red]plan fails[/bold red]: {escape(result.reason)}", highlight=False)
        raise typer.Exit(EXIT_FAILED)
    written = output is not None and result.written(partial=True)
    if written:
        assert output is not None, "written only where there is an output"
        atomic_write_text(output, plan_text(result, problem, "json"))
    steps = len(result.nominal_controls)
    through = f"through {len(via)} waypoint{'s' if len(via) != 1 else ''}"
    if result.success:
        assert result.verification is not None, "a plan that holds has its verification"
        out.print(
            f"[green]plan holds[/green]: {steps} steps {through}, the DFA accepts in state "
            f"{result.dfa_states[-1]}, risk {result.verification.risk[-1]:.3g} ({result.noise_rule} noise rule)",
            highlight=False,
        )
        if result.mission is not None:
            out.print(f"  {mission_text(result.mission)}", highlight=False, soft_wrap=True)
    else:
        out.print(
            f"[bold red]plan fails[/bold red] ({steps} steps {through}): {escape(result.reason)}",
            highlight=False,
            soft_wrap=True,
        )
    if written:
        out.print(
            f"wrote {output}" + ("" if result.success else " (partial: does not satisfy the task)"), highlight=False
        )
    if not result.success:
        raise typer.Exit(EXIT_FAILED)


def main(argv: Optional[list[str]] = None) -> int:
    """Console-script entry point: the app, run by `exits.run_app` (errors to messages and exit codes)."""
    return run_app(app, argv)


def run() -> None:
    """The `simba` console script."""
    sys.exit(main())


if __name__ == "__main__":
    run()
