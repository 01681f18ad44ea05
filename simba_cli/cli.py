"""The `simba` command line: parse flags, call the library, print. No algorithm lives here.

Exit codes: 0 ok; 1 the job ran but did not succeed (no plan found, a check failed); 2 bad input;
130 interrupted.
"""

from __future__ import annotations

import json
import sys
import traceback
from pathlib import Path
from typing import Optional

import click
import typer
from rich.console import Console
from rich.table import Table

from simba_cli import __version__
from simba_cli.io.files import atomic_write_text
from simba_cli.spec.errors import CheckError, FormulaError, SimbaError, SpecError
from simba_cli.spec.loader import load_problem
from simba_cli.spec.schema import problem_json_schema_text
from simba_cli.spec.summary import problem_summary

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130

out = Console()
err = Console(stderr=True)


class _State:
    debug = False


app = typer.Typer(
    name="simba",
    help="Motion planning under motion and sensing uncertainty for LTLf tasks (Planning with SiMBA).\n\n"
         "Exit codes: 0 ok; 1 the job ran but did not succeed; 2 bad input; 130 interrupted.",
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


@app.command()
def validate(files: list[Path] = typer.Argument(..., help="Problem files (YAML or JSON).", show_default=False)
             ) -> None:
    """Check problem files: prints "ok" per file or each error with its file, field and reason.

    Example: simba validate problems/*.yaml
    """
    from simba_cli.logic import check_formulas

    failed = 0
    for path in files:
        try:
            check_formulas(load_problem(path))
        except (SpecError, FormulaError) as exc:
            failed += 1
            err.print(f"[red]error[/red] {exc}", highlight=False, markup=True, soft_wrap=True)
            continue
        out.print(f"ok  {path}", highlight=False)
    if failed:
        raise typer.Exit(EXIT_BAD_INPUT)


@app.command()
def info(file: Path = typer.Argument(..., help="A problem file.", show_default=False),
         as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON.")) -> None:
    """Summarize a problem: dimensions, regions, propositions, formulas, gain, stability, noise map.

    Example: simba info problems/underwater.yaml
    """
    summary = problem_summary(load_problem(file))
    if as_json:
        out.print_json(json.dumps(summary))
        return
    dims = summary["dimensions"]
    out.print(f"[bold]{summary['name']}[/bold]  {summary['file']}")
    if summary["description"]:
        out.print(summary["description"], highlight=False)
    out.print(f"state n={dims['n']}, control m={dims['m']}, measurement p={dims['p']}, "
              f"workspace {dims['workspace']}D {summary['workspace']}, dt={summary['dt']:g} s", highlight=False)
    for note in summary["notes"]:
        out.print(f"note: {note}", highlight=False)
    ctrl = summary["controller"]
    out.print(f"controller K ({'from LQR weights' if ctrl['source'] == 'lqr' else 'given'}): {ctrl['K']}",
              highlight=False)
    out.print(f"closed loop A - BK: spectral radius {ctrl['closed_loop_spectral_radius']:.4f} (stable)",
              highlight=False)

    measure = "area" if dims["workspace"] == 2 else "volume"
    regions = Table("region", "kind", "pieces", measure, title="Regions", title_justify="left")
    for r in summary["regions"]:
        regions.add_row(r["name"], r["kind"], str(r["pieces"]), f"{r[measure]:g}")
    out.print(regions)

    props = Table("proposition", "region", "probability", title="Propositions", title_justify="left")
    for p in summary["propositions"]:
        props.add_row(p["name"], p["region"], f"{p['probability']:g}")
    out.print(props)

    noise = Table("where", "R (diagonal)", title="Measurement noise R(x), first match wins",
                  title_justify="left")
    for entry in summary["noise"]["regions"]:
        noise.add_row(f"in {entry['region']}", _fmt_vec(entry["R_diag"]))
    noise.add_row("elsewhere", _fmt_vec(summary["noise"]["default"]))
    out.print(noise)

    formulas = Table("formula", "LTLf", title="Formulas", title_justify="left")
    for name, text in summary["formulas"].items():
        mark = " (default)" if name == summary["default_formula"] else ""
        formulas.add_row(name + mark, text)
    out.print(formulas)


def _fmt_vec(values: list[float]) -> str:
    return "[" + ", ".join(f"{v:g}" for v in values) + "]"


@app.command()
def schema(output: Path = typer.Option(Path("schemas/problem.schema.json"), "-o", "--output",
                                       help="Where to write the schema ('-' for stdout).")) -> None:
    """Write the problem file's JSON Schema (generated from the model, so it never drifts).

    Example: simba schema -o schemas/problem.schema.json
    """
    text = problem_json_schema_text()
    if str(output) == "-":
        sys.stdout.write(text)
        return
    atomic_write_text(output, text)
    out.print(f"wrote {output}", highlight=False)


def main(argv: Optional[list[str]] = None) -> int:
    """Console-script entry point: run the app and map errors to messages and exit codes."""
    _State.debug = False
    try:
        code = app(args=argv, prog_name="simba", standalone_mode=False)
    except click.exceptions.Abort:
        err.print("interrupted")
        return EXIT_INTERRUPTED
    except KeyboardInterrupt:
        err.print("interrupted")
        return EXIT_INTERRUPTED
    except click.ClickException as exc:
        exc.show()
        return EXIT_BAD_INPUT
    except (SpecError, FormulaError) as exc:
        _report(exc)
        return EXIT_BAD_INPUT
    except CheckError as exc:
        _report(exc)
        return EXIT_FAILED
    except SimbaError as exc:
        _report(exc)
        return EXIT_BAD_INPUT
    return code if isinstance(code, int) else EXIT_OK


def _report(exc: BaseException) -> None:
    if _State.debug:
        traceback.print_exception(exc)
    err.print(f"error: {exc}", highlight=False, markup=False, soft_wrap=True)


def run() -> None:
    """The `simba` console script."""
    sys.exit(main())


if __name__ == "__main__":
    run()
