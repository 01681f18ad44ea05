"""Command-line options and library-call arguments a run cannot honour are refused before any work (exit 2, a
message naming the option)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import CORRIDOR

from simba_cli.cli import main
from simba_cli.errors import SpecError


@pytest.mark.parametrize(
    "args, reason",
    [
        (
            ["plan", str(CORRIDOR), "--set", "max_step=10"],
            "--set max_step: unknown key 'max_step' (did you mean 'max_steps'?)",
        ),
        (["plan", str(CORRIDOR), "--time-limit", "0"], "--time-limit: must be above 0 s and at most 86400 s (got 0)"),
        (
            ["plan", str(CORRIDOR), "--time-limit", "nan"],
            "--time-limit: must be above 0 s and at most 86400 s (got nan)",
        ),
        (["plan", str(CORRIDOR), "--time-limit", "1e9"], "at most 86400 s (got 1e+09)"),
        (["plan", str(CORRIDOR), "--time-limit", "inf"], "at most 86400 s (got inf)"),
        (["bench", str(CORRIDOR), "--time-limit", "0", "--out", "unused"], "--time-limit: must be above 0 s"),
        (
            ["dfa", "phi9", "--problem", str(CORRIDOR)],
            "FORMULA: 'phi9' is neither a formula of the problem (it defines reach",
        ),
        (["schema", "-o", str(CORRIDOR)], "--output: the schema is JSON: give a .json path or - for stdout"),
        (
            ["steer", str(CORRIDOR), "--via", "5,5", "-o", "steered.csv"],
            "--output: the plan is JSON: give a .json path,",
        ),
    ],
)
def test_bad_command_line_options_are_refused(capsys, args, reason):
    assert main(args) == 2
    message = " ".join(capsys.readouterr().err.split())
    assert reason in message and "Traceback" not in message, message


@pytest.mark.parametrize(
    "args",
    [
        ["steer", str(CORRIDOR), "--via", "5,5", "--hold", "1000000000"],
        ["check", str(CORRIDOR), "plan.json", "--monte-carlo", "100000000000"],
        ["plot", str(CORRIDOR), "--monte-carlo", "1000000"],
        ["bench", str(CORRIDOR), "--trials", "1000000000"],
    ],
)
def test_command_line_numbers_are_bounded(capsys, args):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "Invalid value" in err and "Traceback" not in err


def test_set_overrides_honour_the_problem_dependent_limits(capsys):
    code = main(["plan", str(CORRIDOR), "--set", "batch_size=1024", "--set", "max_steps=1000", "-q"])
    assert code == 2 and "--set batch_size: batch_size x max_steps x n^2" in capsys.readouterr().err
    code = main(["plan", str(CORRIDOR), "--set", "min_steps=50", "--set", "max_steps=10", "-q"])
    assert code == 2 and "min_steps (50) must not exceed max_steps (10)" in capsys.readouterr().err


def test_a_negative_seed_is_refused_by_the_option(capsys):
    assert main(["plan", str(CORRIDOR), "--seed", "-1"]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_debug_may_follow_the_command(capsys):
    assert main(["plan", str(CORRIDOR), "--ltlf", "F nowhere", "--debug"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and "unknown proposition 'nowhere'" in err and "No such option" not in err


def test_library_calls_refuse_bounds_the_loop_cannot_honour(corridor):
    from simba_cli.check import monte_carlo
    from simba_cli.errors import PlanningError
    from simba_cli.planning import plan

    for kwargs, reason in [
        ({"seed": -1}, "seed must be an integer >= 0"),
        ({"seed": 1.5}, "seed must be"),
        ({"max_iterations": 0}, "max_iterations must be an integer >= 1"),
        ({"time_limit": math.nan}, "time_limit must be a positive number"),
    ]:
        with pytest.raises(PlanningError, match=reason):
            plan(corridor, "G !wall & F goal", **kwargs)
    result = plan(corridor, "G !wall & F goal", seed=np.int64(1), max_iterations=10)
    assert result.success
    by_seed = monte_carlo(corridor, result, 50, 7)
    by_generator = monte_carlo(corridor, result, 50, np.random.default_rng(7))
    assert by_seed.satisfaction == by_generator.satisfaction
    with pytest.raises(SpecError, match="rng must be a numpy.random.Generator or a seed"):
        monte_carlo(corridor, result, 50, "7")
