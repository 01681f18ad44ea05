"""A task that cannot succeed is told before planning: a clean no-plan result (exit 1) that names the reason, or
a note of validate."""

from __future__ import annotations

import pytest
from helpers import CORRIDOR, CORRIDOR_TEXT, corridor_doc, write_doc

from simba_cli.cli import main


@pytest.mark.parametrize(
    "formula, planner, reason",
    [
        ("false", "sba-simba", "the formula is unsatisfiable"),
        ("false", "abs-based", "the formula is unsatisfiable"),
        ("F (goal & !goal)", "simba-free", "the formula is unsatisfiable"),
        ("F (goal & beacon)", "abs-based", "needs a symbol no belief can hold"),
        ("F (goal & beacon)", "sba-simba", "needs a symbol no belief can hold"),
    ],
)
def test_unsatisfiable_formulas_are_a_clean_no_plan(tmp_path, capsys, formula, planner, reason):
    """`false` crashed the task layer; an unsatisfiable formula is a result (exit 1), told before planning."""
    out = tmp_path / "plan.json"
    code = main(
        [
            "plan",
            str(CORRIDOR),
            "--ltlf",
            formula,
            "-p",
            planner,
            "--max-iterations",
            "2",
            "-o",
            str(out),
            "--write-partial",
        ]
    )
    captured = capsys.readouterr()
    assert code == 1 and not out.exists() and "Traceback" not in captured.err
    assert captured.out.startswith("no plan: ") and reason in " ".join(captured.out.split())
    path = write_doc(tmp_path, CORRIDOR_TEXT.replace("reach: G !wall & F goal", f"reach: '{formula}'"))
    assert main(["validate", str(path)]) == 0
    assert main(["plan", str(path), "-q", "--max-iterations", "2"]) == 1
    assert reason in " ".join(capsys.readouterr().err.split())
    assert main(["steer", str(path), "--via", "17,10"]) == 1
    assert reason in " ".join(capsys.readouterr().out.split())


def test_an_impossible_overlap_names_the_regions(capsys):
    assert main(["plan", str(CORRIDOR), "--ltlf", "G !wall & F (goal & beacon)"]) == 1
    message = " ".join(capsys.readouterr().out.split())
    assert "regions that would have to overlap do not; among them beacon and goal" in message, message


def test_a_start_inside_an_obstacle_names_the_literal_it_breaks(tmp_path, capsys):
    path = write_doc(tmp_path, corridor_doc(initial_belief__mean=[10.0, 4.0, 0, 0]))
    assert main(["plan", str(path)]) == 1
    message = " ".join(capsys.readouterr().out.split())
    assert "the initial belief's label already violates the formula" in message, message
    assert "it needed !wall (P(outside wall) >= 0.95, bound 0" in message, message


def test_validate_notes_a_start_inside_an_obstacle_and_a_target_over_one(tmp_path, capsys):
    doc = corridor_doc(initial_belief__mean=[10.0, 4.0, 0, 0], regions__goal={"box": [[8, 19], [6, 12]]})
    path = write_doc(tmp_path, doc)
    assert main(["validate", str(path)]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "note: the start (10, 4) is inside wall, always avoided by formulas reach, via_beacon" in out, out
    assert (
        "note: goal overlaps wall, always avoided by formulas reach, via_beacon: only the part of goal outside wall"
    ) in out, out
    assert main(["validate", str(CORRIDOR)]) == 0
    assert "always avoided" not in capsys.readouterr().out
