"""A live rich progress bar for `run_bench` on stderr: trials done, ETA, and running success counts."""

from __future__ import annotations

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from simba_cli.bench.run import BenchUpdate


class RichBenchProgress:
    """Use as `with RichBenchProgress() as progress: run_bench(config, progress)`."""

    def __init__(self, console: Console | None = None):
        self.progress = Progress(
            TextColumn("[bold]bench[/bold]"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[counts]}"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            TextColumn("{task.fields[last]}", markup=False),
            console=console or Console(stderr=True),
            transient=False,
        )
        self.task: TaskID | None = None

    def __enter__(self) -> RichBenchProgress:
        self.progress.start()
        return self

    def __exit__(self, *exc) -> None:
        self.progress.stop()

    def __call__(self, update: BenchUpdate) -> None:
        counts = f"[green]{update.successes} solved[/green] {update.done - update.successes} failed"
        if update.errors:
            counts += f" [red]{update.errors} errors[/red]"
        if update.resumed:
            counts += f" ({update.resumed} resumed)"
        last = ""
        if update.record is not None:
            r = update.record
            outcome = "error" if r.error else ("solved" if r.success else "failed")
            time = "" if r.time_s is None else f" {r.time_s:.1f} s"
            last = f"last: {r.problem} {r.formula} {r.planner} #{r.trial} {outcome}{time}"
        if self.task is None:
            self.task = self.progress.add_task("bench", total=update.total, counts=counts, last=last)
        self.progress.update(self.task, completed=update.done, counts=counts, last=last)
