"""SIGTERM and SIGINT end a run with exit 143 or 130 and one word, in process or from outside, and leave no
half-written output."""

from __future__ import annotations

import pytest
from helpers import CORRIDOR, PROBLEMS, interruptible, plan_args

from simba_cli.cli import main


def test_sigterm_maps_to_143_and_sigint_to_130_in_process(tmp_path, monkeypatch, capsys):
    import simba_cli.cli as cli
    from simba_cli.errors import Terminated

    def stop(exc):
        def raiser(*_args, **_kwargs):
            raise exc

        return raiser

    monkeypatch.setattr(cli, "run_plan", stop(Terminated("SIGTERM")))
    assert main(plan_args()) == 143
    assert capsys.readouterr().err.strip() == "terminated"
    monkeypatch.setattr(cli, "run_plan", stop(KeyboardInterrupt()))
    assert main(plan_args()) == 130
    assert capsys.readouterr().err.strip() == "interrupted"
    monkeypatch.setattr(cli, "run_bench", stop(KeyboardInterrupt("SIGTERM")))  # the bench's own handler
    assert main(["bench", str(CORRIDOR), "--out", str(tmp_path / "bench"), "-q"]) == 143


_SIGNALLED = """
import sys
import simba_cli.cli as cli

real = cli.run_plan


def forever(*args, **kwargs):
    sys.stderr.write("planning\\n")
    sys.stderr.flush()
    while True:
        real(*args, **kwargs)


cli.run_plan = forever
sys.exit(cli.main(sys.argv[1:]))
"""


@pytest.mark.parametrize("sig, code, word", [("SIGTERM", 143, "terminated"), ("SIGINT", 130, "interrupted")])
def test_signal_during_planning_leaves_nothing_half_written(tmp_path, sig, code, word):
    import os
    import signal
    import subprocess
    import sys

    out = tmp_path / "plan.json"
    env = {**os.environ, "PYTHONPATH": str(PROBLEMS.parent)}
    proc = subprocess.Popen(
        [sys.executable, "-c", _SIGNALLED, *plan_args("-o", str(out), "--tree", str(tmp_path / "tree.json"))],
        env=env,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=interruptible,
    )
    try:
        assert proc.stderr.readline() == "planning\n"
        proc.send_signal(getattr(signal, sig))
        _, stderr = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == code, stderr
    assert stderr.strip() == word and "Traceback" not in stderr
    assert list(tmp_path.iterdir()) == []


def test_a_sigterm_that_numpy_turned_into_its_own_error_still_exits_143(monkeypatch, capsys):
    """A SIGTERM's exception raised inside a numpy call can come out as numpy's TypeError; the run still ends
    as terminated (exit 143, no traceback), while the same error without a signal stays a bug."""
    import simba_cli.cli as cli
    from simba_cli.exits import Session

    def signalled(_path):
        Session.terminated = True
        raise TypeError("Cannot compare structured arrays unless they have a common dtype")

    monkeypatch.setattr(cli, "read_problem", signalled)
    assert main(["validate", str(CORRIDOR)]) == 143
    assert capsys.readouterr().err.strip() == "terminated"

    def broken(_path):
        raise TypeError("a bug")

    monkeypatch.setattr(cli, "read_problem", broken)
    with pytest.raises(TypeError, match="a bug"):
        main(["validate", str(CORRIDOR)])
