"""Where trials run: one fresh worker process per trial on this machine, or tasks on a Dask cluster.

Local: at most `jobs` processes at a time, each running exactly one trial and sending back its record, so
a crash, a hang or a memory blow-up loses only that trial (recorded as an error). Processes are forked
from a forkserver that has imported the planner once, so starting one costs milliseconds. Workers ignore
SIGINT; on Ctrl-C or SIGTERM the parent stops them and lets KeyboardInterrupt propagate, so only finished
trials are ever reported.
"""

from __future__ import annotations

import multiprocessing
import signal
import time
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait

from simba_cli.bench.config import TrialSpec
from simba_cli.bench.trial import error_record, guarded
from simba_cli.errors import PlanningError
from simba_cli.io.bench import TrialRecord

# A worker still running this long after its trial's time limit is hung: it is killed and recorded.
HANG_FACTOR, HANG_GRACE_S = 2.0, 30.0


def _context():
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["__main__", "simba_cli.bench.trial"])
        return ctx
    return multiprocessing.get_context("spawn")


def _worker(trial_fn, spec: TrialSpec, conn) -> None:
    """Body of a worker process: run one trial, send its record, exit."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    conn.send(guarded(trial_fn, spec))
    conn.close()


@dataclass
class _Running:
    process: multiprocessing.Process
    spec: TrialSpec
    conn: Connection
    started: float

    def hang_deadline(self) -> float | None:
        limit = self.spec.time_limit
        return None if limit is None else self.started + HANG_FACTOR * limit + HANG_GRACE_S


def _exit_reason(code: int | None) -> str:
    if code is not None and code < 0:
        try:
            return f"worker killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"worker killed by signal {-code}"
    return f"worker exited with code {code} before reporting"


def run_local(
    specs: Iterable[TrialSpec],
    trial_fn: Callable[[TrialSpec], TrialRecord],
    jobs: int,
    on_record: Callable[[TrialRecord], None],
) -> None:
    """Run every spec in its own process, `jobs` at a time; call `on_record` as each one finishes."""
    ctx = _context()
    pending: deque[TrialSpec] = deque(specs)
    running: dict[Connection, _Running] = {}
    try:
        while pending or running:
            while pending and len(running) < jobs:
                spec = pending.popleft()
                receive, send = ctx.Pipe(duplex=False)
                process = ctx.Process(
                    target=_worker,
                    args=(trial_fn, spec, send),
                    daemon=True,
                    name=f"simba-trial-{spec.planner}-{spec.trial}",
                )
                process.start()
                send.close()
                running[receive] = _Running(process, spec, receive, time.monotonic())
            deadlines = [d for d in (r.hang_deadline() for r in running.values()) if d is not None]
            timeout = max(0.0, min(deadlines) - time.monotonic()) if deadlines else None
            ready = wait([*running, *(job.process.sentinel for job in running.values())], timeout=timeout)
            for conn in [c for c, job in running.items() if c in ready or job.process.sentinel in ready]:
                on_record(_collect(running.pop(conn)))
            now = time.monotonic()
            for conn, job in list(running.items()):
                deadline = job.hang_deadline()
                if deadline is not None and now >= deadline:
                    del running[conn]
                    job.process.kill()
                    job.process.join()
                    conn.close()
                    on_record(
                        error_record(
                            job.spec,
                            f"worker hung: killed {now - job.started:.0f} s after start "
                            f"(time limit {job.spec.time_limit:g} s)",
                            now - job.started,
                        )
                    )
    finally:
        for job in running.values():
            job.process.terminate()
        for job in running.values():
            job.process.join(5.0)
            if job.process.is_alive():
                job.process.kill()
                job.process.join()
            job.conn.close()


def _collect(job: _Running) -> TrialRecord:
    """The record a finished worker sent, or an error record when it died without one."""
    record = None
    if job.conn.poll():
        try:
            record = job.conn.recv()
        except EOFError:
            pass
    job.process.join()
    job.conn.close()
    if record is not None:
        return record
    code = job.process.exitcode
    if code in (-signal.SIGINT, -signal.SIGTERM):
        raise KeyboardInterrupt(f"trial worker stopped by {signal.Signals(-code).name}")
    return error_record(job.spec, _exit_reason(code), time.monotonic() - job.started)


def dask_client(scheduler):
    """A Dask client of the scheduler at `scheduler` (an address or a cluster object); PlanningError when Dask is
    not installed or the scheduler does not answer (before a bench writes anything)."""
    try:
        from distributed import Client
    except ImportError as exc:
        raise PlanningError("--scheduler needs Dask distributed: pip install 'simba-planner[dask]'") from exc
    try:
        return Client(scheduler, timeout="20s")
    except (OSError, TimeoutError) as exc:
        raise PlanningError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from exc


def run_dask(
    specs: Iterable[TrialSpec],
    trial_fn: Callable[[TrialSpec], TrialRecord],
    client,
    on_record: Callable[[TrialRecord], None],
) -> None:
    """Submit every spec as a task to the Dask `client` (`dask_client`)."""
    from distributed import as_completed

    futures = {}
    try:
        for spec in specs:
            key = "simba-trial-" + "-".join(map(str, spec.key)) + f"-{spec.seed}"
            futures[client.submit(guarded, trial_fn, spec, key=key, pure=False, retries=0)] = spec
        for future in as_completed(list(futures)):
            spec = futures.pop(future)
            try:
                record = future.result()
            except Exception as exc:  # noqa: BLE001 - a lost worker (KilledWorker) loses only this trial
                record = error_record(spec, f"{type(exc).__name__}: {exc}".replace("\n", " "), None)
            future.release()
            on_record(record)
    finally:
        if futures:
            client.cancel(list(futures))
        client.close()
