"""`simba bench`: reproducible, parallel, resumable benchmark tables like the paper's Table I."""

from simba_cli.bench.config import BenchConfig, TrialSpec, default_jobs, prepare, trial_seed
from simba_cli.bench.machine import machine_info, numerics_info
from simba_cli.bench.run import BenchSummary, BenchUpdate, command_line, run_bench
from simba_cli.bench.stats import SummaryRow, summarize
from simba_cli.bench.table import render_table, summary_markdown
from simba_cli.bench.trial import run_trial

__all__ = [
    "BenchConfig",
    "BenchSummary",
    "BenchUpdate",
    "SummaryRow",
    "TrialSpec",
    "command_line",
    "default_jobs",
    "machine_info",
    "numerics_info",
    "prepare",
    "render_table",
    "run_bench",
    "run_trial",
    "summarize",
    "summary_markdown",
    "trial_seed",
]
