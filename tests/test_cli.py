"""The command line as a user drives it: exit codes, outputs, reproducibility, nothing half-written."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import yaml
from helpers import PROBLEMS, TINY_RUN

from simba_cli import __version__
from simba_cli.cli import main
from simba_cli.problem.loader import load_problem

CORRIDOR = str(PROBLEMS / "corridor.yaml")
UNDERWATER = str(PROBLEMS / "underwater.yaml")


def _plan(tmp_path: Path, name: str, *args: str) -> tuple[int, Path]:
    out = tmp_path / name
    return main(["plan", CORRIDOR, "--max-iterations", "20", "-o", str(out), "--quiet", *args]), out


def test_version(capsys):
    assert main(["--version"]) == 0
    assert __version__ in capsys.readouterr().out


def test_plan_writes_a_verified_plan(tmp_path):
    code, out = _plan(tmp_path, "plan.json", "--seed", "3")
    assert code == 0
    doc = json.loads(out.read_text())
    assert doc["success"] is True and doc["problem"] == "corridor" and doc["seed"] == 3
    steps = doc["steps"]
    assert steps[0]["k"] == 0 and steps[-1]["nominal_control"] is None
    assert sum(seg["steps"] for seg in doc["controls"]) == len(steps) - 1
    assert "goal" in steps[-1]["symbol"] and all("!wall" in st["symbol"] for st in steps)
    assert {"inside", "outside"} <= set(steps[0]["bounds"]["goal"])
    assert not list(tmp_path.glob(".*.tmp"))


def test_same_seed_same_plan(tmp_path):
    _, first = _plan(tmp_path, "a.json", "--seed", "5")
    _, second = _plan(tmp_path, "b.json", "--seed", "5")
    a, b = (json.loads(p.read_text()) for p in (first, second))
    for doc in (a, b):
        doc.pop("time_s")
        doc["cost"].pop("history")  # its entries are (wall-clock seconds, cost)
    assert a == b


def test_plan_to_stdout_and_csv(tmp_path, capsys):
    assert main(["plan", CORRIDOR, "--max-iterations", "20", "-o", "-", "--quiet"]) == 0
    assert json.loads(capsys.readouterr().out)["success"] is True
    code, out = _plan(tmp_path, "plan.csv", "--format", "csv")
    header = out.read_text().splitlines()[0].split(",")
    assert code == 0 and header[:3] == ["k", "x0", "x1"] and "q" in header and "symbol" in header


def test_no_plan_exits_1_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "plan.json"
    code = main(
        [
            "plan",
            UNDERWATER,
            *TINY_RUN,
            "-o",
            str(out),
        ]
    )
    captured = capsys.readouterr()
    assert code == 1 and not out.exists()
    assert "no plan" in captured.out


def test_write_partial_marks_the_branch(tmp_path):
    out = tmp_path / "partial.json"
    code = main(
        [
            "plan",
            UNDERWATER,
            *TINY_RUN,
            "-o",
            str(out),
            "--write-partial",
            "--quiet",
        ]
    )
    doc = json.loads(out.read_text())
    assert code == 1 and doc["success"] is False and doc["partial"] is True and doc["steps"]


@pytest.mark.parametrize(
    "args, field",
    [
        (["--set", "no_such_option=1"], "--set"),
        (["--set", "bias_probability=2"], "--set"),
        (["--formula", "phi9"], "formulas"),
        (["--ltlf", "G !wall & F nowhere"], "nowhere"),
    ],
)
def test_plan_bad_input_exit_2(args, field, capsys):
    assert main(["plan", CORRIDOR, "--max-iterations", "1", *args]) == 2
    assert field in capsys.readouterr().err


def test_tree_export(tmp_path):
    tree = tmp_path / "tree.json"
    code, _ = _plan(tmp_path, "plan.json", "--tree", str(tree))
    doc = json.loads(tree.read_text())
    assert code == 0 and "belief_tree" in doc


@pytest.mark.parametrize(
    "args",
    [
        ["no-such-command"],
        ["plan"],  # missing PROBLEM_FILE
        ["plan", CORRIDOR, "--no-such-flag"],
        ["plan", CORRIDOR, "--planner", "rrt"],  # not one of PLANNERS
        ["check", CORRIDOR, "plan.json", "--filter-noise", "psychic"],
        ["plan", CORRIDOR, "--max-iterations", "zero"],
    ],
)
def test_usage_errors_exit_2(args, capsys):
    """typer's own usage errors (unknown command or option, missing argument, bad value) come back from
    main as exit code 2, with typer's message on stderr and no traceback."""
    code = main(args)
    assert isinstance(code, int) and code == 2
    err = capsys.readouterr().err
    assert "Usage" in err and "Traceback" not in err


def test_main_returns_exit_codes_and_help_exits_0(capsys):
    assert main(["--help"]) == 0
    assert "plan" in capsys.readouterr().out
    assert main(["validate", CORRIDOR]) == 0
    assert main(["validate", str(PROBLEMS / "no_such_problem.yaml")]) == 2
    capsys.readouterr()


def test_interrupt_exits_130(monkeypatch, capsys):
    import simba_cli.cli as cli

    def interrupted(*_args, **_kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "run_plan", interrupted)
    assert main(["plan", CORRIDOR, "--max-iterations", "1", "--quiet"]) == 130
    assert "Traceback" not in capsys.readouterr().err


def test_cli_module_does_not_import_click():
    import ast

    import simba_cli.cli as cli

    tree = ast.parse(Path(cli.__file__).read_text())
    imported = {
        alias.name.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names
    }
    imported |= {
        node.module.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) and node.module
    }
    assert "click" not in imported and "typer" in imported


def test_dfa_json_shape(capsys):
    assert main(["dfa", "G !o & F (a & F c)", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["states"] == 4 and doc["sink"] is not None and doc["accepting"]
    assert {t["from"] for t in doc["transitions"]} == set(range(doc["states"]))


def test_dfa_with_problem_reports_pruning(capsys):
    assert main(["dfa", "phi3", "--problem", UNDERWATER]) == 0
    assert "pruning:" in capsys.readouterr().out


def test_dfa_formula_error_has_caret(capsys):
    assert main(["dfa", "F (a & "]) == 2
    err = capsys.readouterr().err
    assert "column 8" in err and "^" in err


def test_info_json(capsys):
    assert main(["info", UNDERWATER, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["dimensions"] == {"n": 4, "m": 2, "p": 4, "workspace": 2}
    assert doc["controller"]["closed_loop_spectral_radius"] < 1
    # the spread a belief needs for each inside literal, beside the tightest any belief gets
    a = next(p for p in doc["propositions"] if p["name"] == "a")
    assert a["spread_limit"] == pytest.approx(10.0 / 1.6448536, rel=1e-6)  # a: a 20 m box at 0.95
    assert 0 < doc["tightest_spread"] < min(p["spread_limit"] for p in doc["propositions"])
    # o is only avoided (G !o): no formula needs it inside; K and the system come in full precision
    assert {p["name"]: p["needed_inside"] for p in doc["propositions"]} == {"a": True, "b": True, "c": True, "o": False}
    assert doc["system"]["A"][0] == [1, 0, 0.5, 0] and len(doc["initial_belief"]["estimate_covariance"]) == 4


def test_info_shows_a_correlated_measurement_noise_in_full(tmp_path, capsys):
    """A non-diagonal R is shown by rows (text) and as the full matrix (--json), never cut to its diagonal."""
    import yaml
    from helpers import DATA

    doc = yaml.safe_load((DATA / "minimal.yaml").read_text())
    doc["measurement_noise"]["default"] = [[1, 0.3, 0, 0], [0.3, 2, 0, 0], [0, 0, 0.01, 0], [0, 0, 0, 0.01]]
    path = tmp_path / "correlated.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["info", str(path)]) == 0
    text = capsys.readouterr().out
    assert "R (rows)" in text and "[1, 0.3, 0, 0]; [0.3, 2, 0, 0]" in text
    assert main(["info", str(path), "--json"]) == 0
    noise = json.loads(capsys.readouterr().out)["noise"]
    assert noise["default"][0] == [1, 0.3, 0, 0] and noise["regions"][0]["R"][2][2] == 0.01
    assert main(["info", UNDERWATER]) == 0
    assert "R (diagonal)" in capsys.readouterr().out


def test_atomic_write_uses_the_umask(tmp_path):
    import os

    from simba_cli.io.files import atomic_write_text

    old = os.umask(0o022)
    try:
        path = atomic_write_text(tmp_path / "x.txt", "hi")
    finally:
        os.umask(old)
    assert path.read_text() == "hi" and (path.stat().st_mode & 0o777) == 0o644


def test_check_passes_an_untouched_plan_and_fails_a_tampered_one(tmp_path, capsys):
    code, out = _plan(tmp_path, "plan.json", "--seed", "2")
    assert code == 0
    assert main(["check", CORRIDOR, str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["check"]["ok"] and "monte_carlo" not in doc
    plan = json.loads(out.read_text())
    plan["controls"][0]["u_check"] = [-1.0, -1.0]
    tampered = tmp_path / "tampered.json"
    tampered.write_text(json.dumps(plan))
    assert main(["check", CORRIDOR, str(tampered)]) == 1
    assert "does not hold" in capsys.readouterr().out


def test_check_with_monte_carlo(tmp_path, capsys):
    code, out = _plan(tmp_path, "plan.json", "--seed", "2")
    assert code == 0
    assert main(["check", CORRIDOR, str(out), "--monte-carlo", "500", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["check"]["ok"] and doc["monte_carlo"]["runs"] == 500 and doc["monte_carlo"]["ok"]
    assert main(["check", CORRIDOR, str(out), "--monte-carlo", "200"]) == 0
    assert "Monte Carlo: 200 runs" in capsys.readouterr().out


def test_check_refuses_a_plan_for_another_problem(tmp_path, capsys):
    _, out = _plan(tmp_path, "plan.json")
    assert main(["check", UNDERWATER, str(out)]) == 2
    assert "problem_sha256" in capsys.readouterr().err


def test_plot_writes_png_of_a_problem(tmp_path, capsys):
    png = tmp_path / "bare.png"
    assert main(["plot", CORRIDOR, "-o", str(png)]) == 0
    assert png.stat().st_size > 10_000 and f"wrote {png}" in capsys.readouterr().out
    assert main(["plot", CORRIDOR, "-o", str(tmp_path / "x.bmp")]) == 2
    _, out = _plan(tmp_path, "plan.json")
    assert main(["plot", CORRIDOR, "-o", str(tmp_path / "mc.png"), "--monte-carlo", "20"]) == 2
    assert "needs a plan" in capsys.readouterr().err
    assert main(["plot", UNDERWATER, str(out), "-o", str(tmp_path / "other.png")]) == 2
    assert "problem_sha256" in capsys.readouterr().err


def test_plot_writes_png_of_a_plan(tmp_path):
    _, out = _plan(tmp_path, "plan.json")
    png = tmp_path / "plan.png"
    assert main(["plot", CORRIDOR, str(out), "-o", str(png)]) == 0
    assert png.stat().st_size > 10_000


def test_plot_writes_png_with_monte_carlo_paths(tmp_path):
    _, out = _plan(tmp_path, "plan.json")
    png = tmp_path / "plan.png"
    assert main(["plot", CORRIDOR, str(out), "-o", str(png), "--monte-carlo", "20"]) == 0
    assert png.stat().st_size > 10_000


def test_bench_writes_its_table(tmp_path, capsys):
    out = tmp_path / "bench"
    assert (
        main(
            [
                "bench",
                CORRIDOR,
                "--formulas",
                "reach",
                "--planners",
                "sba-simba",
                "--trials",
                "2",
                "--max-iterations",
                "20",
                "--jobs",
                "1",
                "--out",
                str(out),
                "--quiet",
            ]
        )
        == 0
    )
    rows = (out / "trials.csv").read_text().splitlines()
    assert len(rows) == 3 and rows[0].startswith("problem,formula,planner,trial,seed,success")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["rows"][0]["trials"] == 2 and (out / "summary.md").exists()
    assert "sba-simba" in capsys.readouterr().out


def test_plan_json_reports_why_no_plan_was_found(capsys):
    code = main(
        ["plan", str(PROBLEMS / "underwater.yaml"), "--ltlf", "G !o & G !c & F a", "--max-iterations", "2", "--json"]
    )
    doc = json.loads(capsys.readouterr().out)
    assert code == 1 and doc["success"] is False and doc["stop"] == "max_iterations"
    assert doc["report"]["blocked"][0]["atom"] == "!o" and doc["report"]["needed"][0]["atom"] == "a"
    assert "blocked by !o" in doc["report"]["text"]
    code = main(["plan", str(PROBLEMS / "corridor.yaml"), "--max-iterations", "5", "--json", "--seed", "1"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["success"] and doc["report"] is None and doc["steps"] > 0 and doc["risk"] >= 0


def test_steer_verifies_waypoints_and_names_what_fails(tmp_path, capsys):
    corridor = str(PROBLEMS / "corridor.yaml")
    out = tmp_path / "steered.json"
    assert main(["steer", corridor, "--via", "5,5", "--via", "10,10", "--via", "17,10", "-o", str(out)]) == 0
    assert "plan holds" in capsys.readouterr().out and out.exists()
    assert main(["check", corridor, str(out)]) == 0
    capsys.readouterr()
    assert main(["steer", corridor, "--via", "10,3", "--via", "17,10"]) == 1  # straight through the wall
    text = capsys.readouterr().out
    assert "plan fails" in text and "it needed !wall" in text
    assert main(["steer", corridor, "--via", "10,30"]) == 2
    assert "outside the workspace" in capsys.readouterr().err


def _steered_steps(capsys, *args: str) -> int:
    """The number of steps `simba steer` reports for a plan that holds."""
    assert main(["steer", CORRIDOR, *args]) == 0
    text = capsys.readouterr().out
    assert "plan holds" in text, text
    return int(re.search(r"(\d+) steps through", text).group(1))


def test_steer_dwells_at_a_waypoint_given_with_at(capsys):
    """@STEPS on the last waypoint adds exactly STEPS steps, as --hold does, and the two add up; @0 is no
    dwell; a dwell at an earlier waypoint makes the plan longer and it still holds."""
    base = _steered_steps(capsys, "--via", "5,5", "--via", "10,10", "--via", "17,10")
    assert _steered_steps(capsys, "--via", "5,5", "--via", "10,10", "--via", "17,10@6") == base + 6
    assert _steered_steps(capsys, "--via", "5,5", "--via", "10,10", "--via", "17,10@2", "--hold", "4") == base + 6
    assert _steered_steps(capsys, "--via", "5,5@0", "--via", "10,10", "--via", "17,10") == base
    assert _steered_steps(capsys, "--via", "5,5@10", "--via", "10,10", "--via", "17,10") > base + 5


@pytest.mark.parametrize("given", ["5,5@x", "5,5@-1", "5,5@1.5", "5,5@", "5,5@ ", "5,5@2@3", "5,5@100001"])
def test_a_bad_dwell_is_bad_input_naming_via(capsys, given):
    assert main(["steer", CORRIDOR, "--via", given, "--via", "17,10"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "\n\n" not in err.strip()
    message = " ".join(err.split())
    assert "--via" in message and repr(given) in message and "whole number" in message, message


def test_dwelling_at_the_harbour_radar_takes_the_fix_the_gate_needs(capsys, tmp_path):
    """The example of the README: with a 3 m tolerance the leg to the radar strip turns back at its edge,
    before the belief is surely in it; the planned allocation makes that plan hold by spending risk, and with
    the reference gate fixed in the file it fails at the gate. 3 steps of dwell there take the fix, and the
    plan holds at less risk."""
    harbour = PROBLEMS / "suite" / "harbour.yaml"
    rest = ["--via", "15,10", "--via", "25,10", "--via", "36,4", "--hold", "10", "--tolerance", "3", "-f", "dock"]
    risks = []
    for via in ("11,17", "11,17@3"):
        assert main(["steer", str(harbour), "--via", via, *rest]) == 0
        text = capsys.readouterr().out
        assert "plan holds" in text
        risks.append(float(re.search(r"risk ([0-9.e-]+)", text).group(1)))
    assert risks[1] < risks[0] / 2
    doc = yaml.safe_load(harbour.read_text())
    doc["measurement_noise"]["gate"] = load_problem(harbour).noise.gate
    fixed = tmp_path / "harbour.yaml"
    fixed.write_text(yaml.safe_dump(doc))
    assert main(["steer", str(fixed), "--via", "11,17", *rest]) == 1
    assert "it needed !o" in capsys.readouterr().out
