"""Test-only stand-ins for a bench trial, run in bench worker processes (test_bench.py).

Workers unpickle these functions by reference, so each one imports this module: it imports only the bench
layer (not helpers.py, whose imports are heavier). `fake_trial` derives its whole record from the seed (time
included), so two benches over the same trials give identical files and tables."""

from __future__ import annotations

import os
import signal
import time

import numpy as np

from simba_cli.bench.config import TrialSpec
from simba_cli.io.bench import TrialRecord


def fake_trial(spec: TrialSpec) -> TrialRecord:
    """A record drawn from the trial's seed alone: deterministic, instantaneous."""
    rng = np.random.default_rng(spec.seed)
    success = bool(rng.random() < 0.6)
    limit = spec.time_limit or 10.0
    time_s = round(float(rng.uniform(0.1, limit)), 6) if success else limit
    return TrialRecord(
        spec.problem.name,
        spec.formula,
        spec.planner,
        spec.trial,
        spec.seed,
        success,
        time_s,
        int(rng.integers(1, 100)),
        int(rng.integers(1, 5000)),
        int(rng.integers(0, 300)),
        int(rng.integers(10, 200)) if success else None,
        "",
    )


def slow_trial(spec: TrialSpec) -> TrialRecord:
    time.sleep(0.25)
    return fake_trial(spec)


def crashing_trial(spec: TrialSpec) -> TrialRecord:
    """Trial 0 raises, 1 exits, 2 is killed by SIGKILL (as the OOM killer does); the others are fine."""
    if spec.trial == 0:
        raise ValueError("boom\nsecond line")
    if spec.trial == 1:
        os._exit(3)
    if spec.trial == 2:
        os.kill(os.getpid(), signal.SIGKILL)
    return fake_trial(spec)


def hanging_trial(spec: TrialSpec) -> TrialRecord:
    time.sleep(60)
    return fake_trial(spec)
