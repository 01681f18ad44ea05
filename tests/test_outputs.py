"""Outputs are checked before any work (writable, not an input, not another output), are written atomically
through links and into pipes, and a run that fails leaves none behind."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import CORRIDOR, corridor_doc, plan_args, write_doc

from simba_cli.cli import main
from simba_cli.errors import SpecError


@pytest.mark.parametrize(
    "make, option, reason",
    [
        (lambda d: d.mkdir() or d, "-o", "is a directory"),
        (lambda d: (d.write_text("x"), d / "plan.json")[1], "-o", "is a file, not a folder"),
        (lambda d: (d.write_text("x"), d / "deeper" / "plan.json")[1], "--tree", "is a file, not a folder"),
        (lambda _d: Path("/proc/simba-plan.json"), "-o", "no new file can be made in /proc"),
    ],
)
def test_unwritable_outputs_are_refused_before_planning(tmp_path, capsys, monkeypatch, make, option, reason):
    import simba_cli.cli as cli

    target = make(tmp_path / "target")
    monkeypatch.setattr(cli, "run_plan", lambda *_a, **_k: pytest.fail("planned although the output is unwritable"))
    assert main(plan_args(option, str(target))) == 2
    message = " ".join(capsys.readouterr().err.split())
    assert f"{target}: {'--output' if option == '-o' else option}: " in message and reason in message


@pytest.mark.parametrize(
    "args, reason",
    [
        (["steer", str(CORRIDOR), "--via", "5,5", "-o", "{dir}"], "--output: is a directory"),
        (["plot", str(CORRIDOR), "-o", "{file}/x.png"], "--output: cannot be written"),
        (["schema", "-o", "{dir}"], "--output: is a directory"),
        (["bench", str(CORRIDOR), "--out", "{file}", "-q"], "--out: is a file, not a folder"),
        (["bench", str(CORRIDOR), "--out", "{file}/sub", "-q"], "--out: cannot be written"),
    ],
)
def test_every_command_checks_its_outputs_first(tmp_path, capsys, args, reason):
    (tmp_path / "dir").mkdir()
    (tmp_path / "file").write_text("x")
    args = [a.format(dir=tmp_path / "dir", file=tmp_path / "file") for a in args]
    assert main(args) == 2
    assert reason in " ".join(capsys.readouterr().err.split())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dir", "file"] and not list((tmp_path / "dir").iterdir())


def test_an_output_that_is_an_input_or_another_output_is_refused(tmp_path, capsys):
    problem = write_doc(tmp_path, corridor_doc())
    before = problem.read_text()
    assert main(["plan", str(problem), "-o", str(problem)]) == 2 and problem.read_text() == before
    assert "--output: is also given as the problem file" in " ".join(capsys.readouterr().err.split())
    assert main(["plan", str(problem), "-o", str(tmp_path / "x.json"), "--tree", str(tmp_path / "x.json")]) == 2
    assert "--tree: is also given as --output" in " ".join(capsys.readouterr().err.split())
    assert not (tmp_path / "x.json").exists()


def test_a_write_that_fails_late_is_still_a_message(tmp_path):
    from simba_cli.io.files import atomic_write_text

    (tmp_path / "file").write_text("x")
    with pytest.raises(SpecError, match="cannot write"):
        atomic_write_text(tmp_path / "file" / "plan.json", "{}")


def test_an_output_through_a_link_or_into_a_pipe_keeps_the_link_and_the_pipe(tmp_path):
    """Writing over a symbolic link replaces its target and keeps the link; a named pipe (like /dev/null or
    /dev/stdout, which are not regular files) is written into, not renamed over."""
    import os
    import threading

    from simba_cli.io.files import atomic_write_text

    target, link = tmp_path / "target.json", tmp_path / "link.json"
    target.write_text("old")
    link.symlink_to(target)
    atomic_write_text(link, "new")
    assert link.is_symlink() and target.read_text() == "new"
    pipe = tmp_path / "pipe"
    os.mkfifo(pipe)
    received = []
    reader = threading.Thread(target=lambda: received.append(pipe.read_text()))
    reader.start()
    atomic_write_text(pipe, "through the pipe")
    reader.join(timeout=10)
    assert received == ["through the pipe"] and pipe.is_fifo()


def test_an_unreachable_scheduler_leaves_no_bench_folder(tmp_path, monkeypatch, capsys):
    from simba_cli.bench import run as bench_run
    from simba_cli.errors import PlanningError

    def refuse(scheduler):
        raise PlanningError(f"cannot reach the Dask scheduler at {scheduler}")

    monkeypatch.setattr(bench_run, "dask_client", refuse)
    out = tmp_path / "bench"
    assert (
        main(
            [
                "bench",
                str(CORRIDOR),
                "--trials",
                "1",
                "--max-iterations",
                "1",
                "--scheduler",
                "tcp://127.0.0.1:1",
                "--out",
                str(out),
                "-q",
            ]
        )
        == 2
    )
    assert "cannot reach the Dask scheduler" in capsys.readouterr().err
    assert not out.exists()
