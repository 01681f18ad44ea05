"""`simba bench`: seeds, statistics, files, worker isolation, interrupt and resume, Dask, OMPL log, and the
real planner on the corridor with --jobs 1 and 2.

The machinery tests use `fake_trial` (bench_trials.py): a stand-in trial that derives its whole record from
the seed (time included), so two benches over the same trials must give identical files and tables. The
stand-ins live in their own small module, which imports only the bench layer, so the worker processes that
unpickle them import nothing else of the tests; they are never part of the product.
"""

from __future__ import annotations

import json
import math
import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest
from bench_trials import crashing_trial, fake_trial, hanging_trial
from helpers import PROBLEMS, ROOT, interruptible

from simba_cli.bench import BenchConfig, render_table, run_bench, summary_markdown, trial_seed, workers
from simba_cli.bench.config import name_key, prepare
from simba_cli.bench.machine import KERNEL_VARIABLES
from simba_cli.bench.stats import summarize
from simba_cli.bench.table import best_cells
from simba_cli.errors import SpecError
from simba_cli.io.bench import (
    TRIAL_COLUMNS,
    TrialLog,
    TrialRecord,
    ompl_log_text,
    parse_trials,
    read_trials,
    trial_line,
)

CORRIDOR = str(PROBLEMS / "corridor.yaml")
UNDERWATER = str(PROBLEMS / "underwater.yaml")


def _config(out, **kw) -> BenchConfig:
    base = dict(
        problems=(CORRIDOR,), planners=("sba-simba", "simba-free"), trials=3, time_limit=5.0, seed=7, jobs=2, out=out
    )
    base.update(kw)
    return BenchConfig(**base)


def _rows(path: Path) -> list[str]:
    return path.read_text().splitlines()[1:]


# ---------------------------------------------------------------- seeds


def test_trial_seed_is_the_spawned_child_and_independent_of_order_and_selection():
    s = trial_seed(42, "underwater", "phi2", "sba-simba", 3)
    parent = np.random.SeedSequence(42, spawn_key=tuple(name_key(n) for n in ("underwater", "phi2", "sba-simba")))
    child = parent.spawn(4)[3]
    assert s == int(child.generate_state(1, np.uint64)[0] >> np.uint64(1))
    assert 0 <= s < 2**63
    seeds = {
        trial_seed(42, p, f, pl, t)
        for p in ("a", "b")
        for f in ("phi1", "phi2")
        for pl in ("sba-simba", "geo-simba")
        for t in range(20)
    }
    assert len(seeds) == 160
    assert trial_seed(43, "underwater", "phi2", "sba-simba", 3) != s
    one = {s.key: s.seed for s in prepare(_config("x", formulas=("reach",), planners=("simba-free",))).trials}
    many = {s.key: s.seed for s in prepare(_config("x", trials=5)).trials}
    assert all(many[k] == v for k, v in one.items())


# ---------------------------------------------------------------- statistics


def _rec(success, time_s, trial=0, planner="p", error=""):
    return TrialRecord("prob", "phi", planner, trial, trial, success, time_s, 1, 1, 1, 5 if success else None, error)


def test_statistics_against_hand_computed_values():
    records = [_rec(True, 2.0, 0), _rec(True, 4.0, 1), _rec(False, 9.7, 2), _rec(False, 10.3, 3)]
    (row,) = summarize(records, [("prob", "phi", "p")], {"prob": 10.0})
    # failures count at the 10 s limit: times 2, 4, 10, 10
    assert row.trials == 4 and row.successes == 2 and row.success_rate == 0.5
    assert row.mean_time_s == pytest.approx(6.5)
    assert row.sem_time_s == pytest.approx(math.sqrt(17) / 2)  # sample sd sqrt(51/3), over sqrt(4)
    assert row.median_time_s == pytest.approx(7.0)
    assert row.mean_success_time_s == pytest.approx(3.0)
    assert row.errors == 0
    (none,) = summarize([_rec(False, 3.0), _rec(False, None, 1, error="crash")], [("prob", "phi", "p")], {"prob": 10.0})
    assert none.mean_time_s == 10.0 and none.sem_time_s == 0.0 and none.mean_success_time_s is None
    assert none.errors == 1
    (nolimit,) = summarize([_rec(True, 1.0), _rec(False, 3.0, 1)], [("prob", "phi", "p")], {"prob": None})
    assert nolimit.mean_time_s == 2.0 and nolimit.median_time_s == 2.0
    (single,) = summarize([_rec(True, 1.5)], [("prob", "phi", "p")], {"prob": 10.0})
    assert single.sem_time_s is None


def test_best_per_column_is_bold_with_ties():
    rows = summarize(
        [_rec(True, 2.0, 0, "a"), _rec(True, 1.0, 0, "b"), _rec(False, 5.0, 0, "c")],
        [("prob", "phi", p) for p in "abc"],
        {"prob": 10.0},
    )
    best = best_cells(rows)
    assert {(0, "success"), (1, "success")} <= best and (2, "success") not in best
    assert (1, "mean") in best and (0, "mean") not in best


# ---------------------------------------------------------------- files


def test_trials_csv_round_trip_and_torn_last_line(tmp_path):
    records = [_rec(True, 1.25, 0), _rec(False, None, 1, error='crash, "quoted"\nline')]
    path = tmp_path / "trials.csv"
    with TrialLog(path) as log:
        for r in records:
            log.append(r)
    assert path.read_text().splitlines()[0] == ",".join(TRIAL_COLUMNS)
    assert read_trials(path) == records
    with open(path, "a") as fh:
        fh.write(trial_line(_rec(True, 3.0, 2))[:12])  # a kill in the middle of a write
    assert read_trials(path) == records
    with TrialLog(path) as log:
        log.append(_rec(True, 3.0, 2))
    assert [r.trial for r in read_trials(path)] == [0, 1, 2]
    with pytest.raises(ValueError):
        parse_trials("a,b\n1,2\n")


def _parse_ompl_log(text: str, db: Path) -> None:
    """An independent reader of the OMPL benchmark log, following ompl_benchmark_statistics.py's rules."""
    lines = iter(text.splitlines())
    conn = sqlite3.connect(db)
    c = conn.cursor()
    c.execute("CREATE TABLE experiments (name, timelimit REAL, runcount INTEGER, seed, setup)")
    c.execute(
        "CREATE TABLE runs (planner, time REAL, solved BOOLEAN, seed INTEGER, iterations INTEGER, "
        "graph_states INTEGER, solution_length REAL)"
    )
    assert next(lines).split()[1] == "version"
    name = next(lines).split()[-1]
    assert next(lines).startswith("Running on ") and next(lines).startswith("Starting at ")
    for _ in range(2):
        assert next(lines) == "<<<|"
        setup = []
        while (line := next(lines)) != "|>>>":
            setup.append(line)
    seed_line = next(lines).split()
    assert seed_line[-2:] == ["random", "seed"]
    limit = next(lines).split()
    assert limit[-3:] == ["seconds", "per", "run"]
    assert next(lines).split()[-3:] == ["MB", "per", "run"]
    runs_per = next(lines).split()
    assert runs_per[-3:] == ["runs", "per", "planner"]
    assert next(lines).split()[-3:] == ["collect", "the", "data"]
    assert next(lines) == "0 enum types"
    c.execute(
        "INSERT INTO experiments VALUES (?,?,?,?,?)",
        (name, float(limit[0]), int(runs_per[0]), seed_line[0], "\n".join(setup)),
    )
    planners = int(next(lines).split()[0])
    for _ in range(planners):
        planner = next(lines)
        assert next(lines) == "0 common properties"
        props = ["_".join(next(lines).split()[:-1]) for _ in range(int(next(lines).split()[0]))]
        assert props == ["time", "solved", "seed", "iterations", "graph_states", "solution_length"]
        for _ in range(int(next(lines).split()[0])):
            values = [None if not x else x for x in next(lines).split("; ")[:-1]]
            c.execute("INSERT INTO runs VALUES (?,?,?,?,?,?,?)", (planner, *values))
        assert next(lines) == "."
    conn.commit()
    conn.close()


def test_ompl_log_parses_back(tmp_path):
    runs = {
        "sba-simba": [_rec(True, 1.5, 0), _rec(False, 10.0, 1)],
        "abs-based": [_rec(False, None, 0, error="crash"), _rec(False, 10.0, 1)],
    }
    text = ompl_log_text(
        experiment="prob-phi",
        version="0.1",
        hostname="host",
        date="2024-01-01 00:00:00",
        setup="problem prob\nformula phi: G !o & F a",
        cpuinfo="cpu, 2 cores",
        seed=7,
        time_limit=10.0,
        total_time=21.5,
        runs=runs,
    )
    db = tmp_path / "ompl.db"
    _parse_ompl_log(text, db)
    conn = sqlite3.connect(db)
    assert conn.execute("SELECT name, timelimit, runcount, seed FROM experiments").fetchall() == [
        ("prob-phi", 10.0, 2, "7")
    ]
    rows = conn.execute(
        "SELECT planner, time, solved, seed, iterations, graph_states, solution_length FROM runs"
    ).fetchall()
    assert rows == [
        ("sba-simba", 1.5, 1, 0, 1, 1, 5.0),
        ("sba-simba", 10.0, 0, 1, 1, 1, None),
        ("abs-based", None, 0, 0, 1, 1, None),
        ("abs-based", 10.0, 0, 1, 1, 1, None),
    ]


def test_ompl_reads_our_log(tmp_path):
    """OMPL's own reader (ompl.tools.readBenchmarkLog, what ompl_benchmark_statistics.py and Planner Arena
    use; the `ompl` test extra) loads our log into its SQLite database."""
    tools = pytest.importorskip("ompl.tools")
    runs = {"sba-simba": [_rec(True, 1.5, 5), _rec(False, 10.0, 0)], "abs-based": [_rec(False, 10.0, 1)]}
    log = tmp_path / "prob-phi.log"
    log.write_text(
        ompl_log_text(
            experiment="prob-phi",
            version="0.1",
            hostname="host",
            date="2024-01-01 00:00:00",
            setup="problem prob",
            cpuinfo="cpu, 2 cores",
            seed=7,
            time_limit=10.0,
            total_time=21.5,
            runs=runs,
        )
    )
    tools.readBenchmarkLog(str(tmp_path / "real.db"), [str(log)], False)
    real = sqlite3.connect(tmp_path / "real.db")
    assert sorted(r[0] for r in real.execute("SELECT name FROM plannerConfigs")) == ["abs-based", "sba-simba"]
    assert real.execute("SELECT count(*), sum(solved) FROM runs").fetchone() == (3, 1)


# ---------------------------------------------------------------- the bench machinery


def test_bench_files_do_not_depend_on_the_number_of_workers(tmp_path):
    one = run_bench(_config(tmp_path / "one", jobs=1, ompl_log=True), trial_fn=fake_trial)
    two = run_bench(_config(tmp_path / "two", jobs=2, ompl_log=True), trial_fn=fake_trial)
    assert (tmp_path / "one" / "trials.csv").read_text() == (tmp_path / "two" / "trials.csv").read_text()
    assert len(_rows(tmp_path / "one" / "trials.csv")) == 2 * 2 * 3  # 2 formulas x 2 planners x 3 trials
    assert one.rows == two.rows and one.complete
    data = json.loads((tmp_path / "two" / "summary.json").read_text())
    assert set(data) >= {"command", "time_limit_s", "rows"} and data["time_limit_s"] == 5.0
    assert set(data["rows"][0]) >= {
        "problem",
        "formula",
        "planner",
        "trials",
        "successes",
        "success_rate",
        "mean_time_s",
        "sem_time_s",
        "median_time_s",
        "mean_success_time_s",
    }
    assert "--jobs 2" in data["command"]
    md = (tmp_path / "two" / "summary.md").read_text()
    assert "failed runs counted at the time limit (5 s)" in md and "**" in md
    assert sorted(p.name for p in (tmp_path / "two" / "ompl").iterdir()) == [
        "corridor-reach.log",
        "corridor-via_beacon.log",
    ]
    _parse_ompl_log((tmp_path / "two" / "ompl" / "corridor-reach.log").read_text(), tmp_path / "o.db")
    table = render_table(two)
    assert table.row_count == 4 and "time limit (5 s)" in str(table.caption)


def test_bench_records_the_numerical_build(tmp_path, monkeypatch):
    """summary.json, summary.md and the OMPL log say which numpy, BLAS and SIMD paths the trees were grown with,
    and the kernel-selecting variables that were set: another build may round the last bit differently."""
    monkeypatch.setenv("NPY_DISABLE_CPU_FEATURES", "AVX512_SPR")
    run_bench(
        _config(tmp_path, formulas=("reach",), planners=("sba-simba",), trials=1, ompl_log=True), trial_fn=fake_trial
    )
    numerics = json.loads((tmp_path / "summary.json").read_text())["machine"]["numerics"]
    assert numerics["numpy"] == np.__version__ and numerics["blas"]
    assert all(isinstance(numerics[k], list) for k in ("simd_baseline", "simd_found"))
    assert numerics["environment"] == {k: os.environ[k] for k in KERNEL_VARIABLES if k in os.environ}
    assert numerics["environment"]["NPY_DISABLE_CPU_FEATURES"] == "AVX512_SPR"
    line = f"numpy {np.__version__} (SIMD"
    assert line in (tmp_path / "summary.md").read_text()
    assert line in (tmp_path / "ompl" / "corridor-reach.log").read_text()


def test_a_crash_loses_only_its_trial(tmp_path):
    summary = run_bench(
        _config(tmp_path, formulas=("reach",), planners=("sba-simba",), trials=5), trial_fn=crashing_trial
    )
    records = {r.trial: r for r in read_trials(tmp_path / "trials.csv")}
    assert sorted(records) == [0, 1, 2, 3, 4]
    assert records[0].error == "ValueError: boom second line"
    assert "exited with code 3" in records[1].error
    assert "SIGKILL" in records[2].error
    assert not records[3].error and not records[4].error
    assert summary.rows[0].errors == 3 and summary.rows[0].trials == 5


def test_a_hung_worker_is_killed_and_recorded(tmp_path, monkeypatch):
    monkeypatch.setattr(workers, "HANG_GRACE_S", 0.5)
    run_bench(
        _config(tmp_path, formulas=("reach",), planners=("sba-simba",), trials=1, time_limit=0.1),
        trial_fn=hanging_trial,
    )
    (record,) = read_trials(tmp_path / "trials.csv")
    assert "hung" in record.error and not record.success


def test_an_existing_bench_needs_resume_and_the_same_settings(tmp_path):
    run_bench(_config(tmp_path, trials=1), trial_fn=fake_trial)
    with pytest.raises(SpecError, match="--resume"):
        run_bench(_config(tmp_path, trials=1), trial_fn=fake_trial)
    with pytest.raises(SpecError, match="seed"):
        run_bench(_config(tmp_path, trials=1, seed=8, resume=True), trial_fn=fake_trial)
    with pytest.raises(SpecError, match="was run with time limit 5 s, not with time limit 6 s"):
        run_bench(_config(tmp_path, trials=1, time_limit=6.0, resume=True), trial_fn=fake_trial)
    budget = dict(trials=1, time_limit=None, max_iterations=3)
    run_bench(_config(tmp_path / "budget", **budget), trial_fn=fake_trial)
    with pytest.raises(SpecError, match="was run without a time limit, not with time limit 5 s"):
        run_bench(_config(tmp_path / "budget", **{**budget, "time_limit": 5.0}, resume=True), trial_fn=fake_trial)
    grown = run_bench(_config(tmp_path, trials=2, resume=True), trial_fn=fake_trial)
    assert all(r.trials == 2 for r in grown.rows)


def test_bad_selections_are_spec_errors(tmp_path):
    with pytest.raises(SpecError, match="phi9"):
        prepare(_config(tmp_path, formulas=("phi9",)))
    with pytest.raises(SpecError, match="planner"):
        prepare(_config(tmp_path, planners=("rrt",)))
    with pytest.raises(SpecError, match="reach"):
        prepare(_config(tmp_path, problems=(CORRIDOR, UNDERWATER), formulas=("reach",)))


_INTERRUPTED = textwrap.dedent("""
    import sys
    from simba_cli.bench import BenchConfig, run_bench
    from bench_trials import slow_trial
    config = BenchConfig(problems=(sys.argv[1],), planners=("sba-simba", "simba-free"), trials=4,
                         time_limit=5.0, seed=7, jobs=2, out=sys.argv[2], resume=sys.argv[3] == "resume")
    try:
        run_bench(config, trial_fn=slow_trial)
    except KeyboardInterrupt:
        sys.exit(130)
""")


def test_interrupted_bench_keeps_finished_trials_and_resumes_to_the_same_table(tmp_path):
    """Ctrl-C, then SIGTERM during the resumed run, then a resume that finishes: no finished trial is lost."""
    out = tmp_path / "bench"
    csv_path = out / "trials.csv"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "tests"), str(ROOT)])}

    def start(mode: str) -> subprocess.Popen:
        return subprocess.Popen(
            [sys.executable, "-c", _INTERRUPTED, CORRIDOR, str(out), mode],
            env=env,
            stderr=subprocess.PIPE,
            text=True,
            preexec_fn=interruptible,
        )

    def interrupt(proc: subprocess.Popen, sig: int, rows: int) -> list[str]:
        deadline = time.monotonic() + 120
        while (
            time.monotonic() < deadline
            and proc.poll() is None
            and not (csv_path.exists() and len(_rows(csv_path)) >= rows)
        ):
            time.sleep(0.05)
        proc.send_signal(sig)
        _, stderr = proc.communicate(timeout=60)
        assert proc.returncode == 130, stderr
        kept = _rows(csv_path)
        assert all(len(line.split(",")) == len(TRIAL_COLUMNS) for line in kept)
        assert len(set(kept)) == len(kept) < 16
        assert not json.loads((out / "summary.json").read_text())["complete"]
        return kept

    first = interrupt(start("fresh"), signal.SIGINT, 3)
    assert len(first) >= 3
    second = interrupt(start("resume"), signal.SIGTERM, len(first) + 2)
    assert set(first) <= set(second) and len(second) >= len(first) + 2
    done = start("resume")
    _, stderr = done.communicate(timeout=300)
    assert done.returncode == 0, stderr
    final = _rows(csv_path)
    assert set(second) <= set(final) and len(final) == 16
    straight = run_bench(_config(tmp_path / "straight", trials=4), trial_fn=fake_trial)
    assert (tmp_path / "straight" / "trials.csv").read_text() == csv_path.read_text()
    data = json.loads((out / "summary.json").read_text())
    assert data["complete"] and data["rows"] == [asdict(r) for r in straight.rows]


def test_dask_local_cluster_gives_the_same_trials(tmp_path):
    distributed = pytest.importorskip("distributed")
    import dask

    config = dict(formulas=("reach",), planners=("sba-simba",), trials=5)
    local = run_bench(_config(tmp_path / "local", **config), trial_fn=fake_trial)
    # One trial per worker at a time, and one retry for a task whose worker died (the defaults are 1.1, 3).
    with (
        dask.config.set({"distributed.scheduler.worker-saturation": 1.0, "distributed.scheduler.allowed-failures": 1}),
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
    ):
        remote = run_bench(
            _config(tmp_path / "dask", scheduler=cluster.scheduler_address, **config), trial_fn=crashing_trial
        )
    assert "--scheduler" in remote.command
    records = {r.trial: r for r in read_trials(tmp_path / "dask" / "trials.csv")}
    expected = {r.trial: r for r in read_trials(tmp_path / "local" / "trials.csv")}
    assert sorted(records) == sorted(expected) == [0, 1, 2, 3, 4]
    assert records[3] == expected[3] and records[4] == expected[4]
    assert records[0].error == "ValueError: boom second line"
    assert all(records[t].error.startswith("KilledWorker") for t in (1, 2))  # the worker died: only this trial
    assert remote.rows[0].errors == 3 and local.rows[0].errors == 0


def test_summary_markdown_has_paper_layout(tmp_path):
    summary = run_bench(_config(tmp_path), trial_fn=fake_trial)
    md = summary_markdown(summary)
    assert "## Paper layout" in md and "| planner | reach | via_beacon |" in md
    assert summary.command in md


# ---------------------------------------------------------------- the real planner


def _without_times(path: Path) -> list[list[str]]:
    """The rows without the columns that hold wall-clock times (time_s, and cost_history's seconds)."""
    timed = {TRIAL_COLUMNS.index("time_s"), TRIAL_COLUMNS.index("cost_history")}
    return [[cell for i, cell in enumerate(line.split(",")) if i not in timed] for line in _rows(path)]


def test_corridor_bench_is_identical_with_one_and_two_workers(tmp_path):
    config = dict(
        formulas=("reach",), planners=("sba-simba", "simba-free"), trials=3, time_limit=None, max_iterations=3
    )
    one = run_bench(_config(tmp_path / "one", jobs=1, **config))
    two = run_bench(_config(tmp_path / "two", jobs=2, **config))
    assert _without_times(tmp_path / "one" / "trials.csv") == _without_times(tmp_path / "two" / "trials.csv")
    records = read_trials(tmp_path / "one" / "trials.csv")
    assert len(records) == 6 and not any(r.error for r in records)
    assert all(r.iterations is not None and r.belief_vertices for r in records)
    assert all((r.plan_steps or 0) > 0 for r in records if r.success)
    assert [r.successes for r in one.rows] == [r.successes for r in two.rows]


def test_bench_records_the_noise_rule_and_the_monte_carlo_column(tmp_path):
    config = dict(formulas=("reach",), planners=("sba-simba",), trials=2, time_limit=None, max_iterations=5, jobs=1)
    paper = run_bench(_config(tmp_path / "paper", noise_rule="paper", monte_carlo=300, **config))
    records = read_trials(tmp_path / "paper" / "trials.csv")
    assert {r.noise_rule for r in records} == {"paper"} and all(r.success for r in records)
    assert all(r.mc_runs == 300 and 0.5 < r.mc_satisfaction <= 1.0 and r.mc_violations == 0 for r in records)
    (row,) = paper.rows
    assert row.noise_rule == "paper" and row.mc_trials == 2
    assert row.mean_satisfaction == pytest.approx(np.mean([r.mc_satisfaction for r in records]))
    assert "Noise rule: paper" in summary_markdown(paper) and "traces (MC)" in summary_markdown(paper)
    stored = json.loads((tmp_path / "paper" / "summary.json").read_text())
    assert stored["problems"][0]["noise_rule"] == "paper" and stored["monte_carlo"] == 300
    with pytest.raises(SpecError, match="paper noise rule"):
        run_bench(_config(tmp_path / "paper", noise_rule="gated", monte_carlo=300, resume=True, **config))
    gated = run_bench(_config(tmp_path / "gated", **config))
    assert gated.rows[0].noise_rule == "gated" and gated.rows[0].mc_trials == 0
    assert "traces (MC)" not in summary_markdown(gated)


def test_trials_of_benches_before_noise_rules_read_as_the_paper_rule():
    old = ",".join(TRIAL_COLUMNS[:12]) + "\nprob,phi,p,0,1,true,1.5,1,10,5,7,\n"
    (record,) = parse_trials(old)
    assert record.noise_rule == "paper" and record.mc_runs is None and record.success


def test_trials_record_whether_the_guide_found_a_path_and_resume_rewrites_an_earlier_header(tmp_path):
    """guide_found is true or false for the guided planners and abs-based, empty for simba-free; a bench folder
    written before the column exists resumes: its file is rewritten with today's header before rows are
    appended, so it reads back whole."""
    config = dict(
        formulas=("reach",), planners=("sba-simba", "simba-free"), trials=1, time_limit=None, max_iterations=5, jobs=1
    )
    run_bench(_config(tmp_path / "b", **config))
    records = {r.planner: r for r in read_trials(tmp_path / "b" / "trials.csv")}
    assert records["sba-simba"].guide_found in (True, False) and records["simba-free"].guide_found is None
    csv_path = tmp_path / "b" / "trials.csv"
    lines = csv_path.read_text().splitlines()
    first = next(line for line in lines[1:] if ",sba-simba," in line)
    csv_path.write_text(",".join(TRIAL_COLUMNS[:16]) + "\n" + ",".join(first.split(",")[:16]) + "\n")
    run_bench(_config(tmp_path / "b", resume=True, **config))
    assert csv_path.read_text().splitlines()[0] == ",".join(TRIAL_COLUMNS)
    again = {r.planner: r for r in read_trials(csv_path)}
    assert set(again) == {"sba-simba", "simba-free"} and again["sba-simba"].guide_found is None
    assert again["simba-free"].success == records["simba-free"].success


def test_a_mixed_table_s_caption_says_which_problems_used_which_noise_rule():
    from types import SimpleNamespace

    from simba_cli.bench.table import caption

    rows = [
        SimpleNamespace(
            time_limit_s=60.0,
            noise_rule=rule,
            problem=name,
            mc_trials=0,
            mean_risk=None,
            mean_mission=None,
            mean_cost=None,
            mean_first_cost=None,
        )
        for rule, name in (("gated", "lab"), ("paper", "corridor"), ("gated", "maze"))
    ]
    assert caption(SimpleNamespace(rows=rows)).endswith("Noise rule: gated (lab, maze), paper (corridor).")
    assert caption(SimpleNamespace(rows=rows[:1])).endswith("Noise rule: gated.")


def test_trials_record_the_charged_risk_of_a_found_plan_and_the_table_its_mean(tmp_path):
    """plan_risk is the verified plan's risk after its last step (gated rule), empty for a failed trial and in
    the rows of benches before the column; the table shows its mean where there is one."""
    config = dict(formulas=("reach",), planners=("sba-simba",), trials=2, time_limit=None, max_iterations=5, jobs=1)
    summary = run_bench(_config(tmp_path / "b", **config))
    records = read_trials(tmp_path / "b" / "trials.csv")
    for r in records:
        assert (r.plan_risk is not None) == r.success
        assert r.plan_risk is None or 0.0 <= r.plan_risk < 1.0
    risks = [r.plan_risk for r in records if r.plan_risk is not None]
    assert risks, "the corridor is solved within 5 iterations"
    assert summary.rows[0].mean_risk == pytest.approx(sum(risks) / len(risks))
    assert "| risk |" in summary_markdown(summary)
    older = ",".join(TRIAL_COLUMNS[:17]) + "\nprob,phi,p,0,1,true,1.5,1,10,5,7,,gated,,,,true\n"
    (record,) = parse_trials(older)
    assert record.plan_risk is None and record.guide_found is True
