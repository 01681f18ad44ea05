"""A problem file that cannot be read as a document (bad encoding, duplicate keys, runaway nesting, alias
bombs, oversize, overlong numbers) is refused naming the file, and every command reads the whole problem."""

from __future__ import annotations

import pytest
from helpers import CORRIDOR_TEXT, corridor_doc, refused, write_doc

from simba_cli.cli import main
from simba_cli.problem.documents import MAX_NESTING, MAX_VALUES
from simba_cli.problem.loader import load_problem


def test_duplicate_yaml_keys_name_the_second_line(tmp_path, capsys):
    text = CORRIDOR_TEXT.replace(
        "goal: {region: goal, probability: 0.95}", "goal: {region: goal, probability: 0.95, probability: 0.6}"
    )
    line = text.splitlines().index("  goal: {region: goal, probability: 0.95, probability: 0.6}") + 1
    refused(capsys, write_doc(tmp_path, text), "", f"duplicate key 'probability' at line {line}")
    text = CORRIDOR_TEXT.replace(
        "  beacon: {box: [[0, 6], [0, 6]]}", "  beacon: {box: [[0, 6], [0, 6]]}\n  beacon: {box: [[0, 5], [0, 5]]}"
    )
    line = text.splitlines().index("  beacon: {box: [[0, 5], [0, 5]]}") + 1
    message = refused(capsys, write_doc(tmp_path, text), "", f"duplicate key 'beacon' at line {line}")
    assert f"the first is at line {line - 1}" in message


def test_yaml_merge_keys_are_not_duplicates(tmp_path):
    """`<<: *anchor` merges a mapping; a key given beside it overrides the merged one by design."""
    text = CORRIDOR_TEXT.replace(
        "  goal: {region: goal, probability: 0.95}\n  beacon: {region: beacon, probability: 0.95}",
        "  goal: &p {region: goal, probability: 0.95}\n  beacon: {<<: *p, region: beacon}",
    )
    assert "<<: *p" in text
    problem = load_problem(write_doc(tmp_path, text))
    assert problem.propositions["beacon"].region == "beacon" and problem.propositions["beacon"].probability == 0.95


def test_duplicate_json_keys_name_the_second_line(tmp_path, capsys):
    import json

    text = json.dumps(corridor_doc(), indent=1).replace(
        '"probability": 0.95', '"probability": 0.95, "probability": 0.6', 1
    )
    line = next(i for i, row in enumerate(text.splitlines(), 1) if row.count('"probability"') == 2)
    refused(capsys, write_doc(tmp_path, text, "problem.json"), "", f"duplicate key 'probability' at line {line}")


@pytest.mark.parametrize(
    "name, text, reason",
    [
        (
            "deep.yaml",
            CORRIDOR_TEXT + "extra: " + "[" * 100_000 + "]" * 100_000 + "\n",
            f"nest more than {MAX_NESTING} levels deep at line",
        ),
        (
            "deep.json",
            '{"a": ' + "[" * 100_000 + "]" * 100_000 + "}",
            f"nest more than {MAX_NESTING} levels deep at line 1",
        ),
        ("medium.json", '{"a": ' + "[" * 500 + "]" * 500 + "}", f"nest more than {MAX_NESTING} levels deep at a"),
        ("binary.yaml", "\udcff", "not UTF-8 text"),
        ("nul.yaml", "name: a\x00b\n", "NUL byte"),
    ],
    ids=lambda value: value if isinstance(value, str) and len(value) < 20 else "",
)
def test_unreadable_documents_are_refused(tmp_path, capsys, name, text, reason):
    path = tmp_path / name
    path.write_bytes(text.encode("utf-8", "surrogateescape"))
    refused(capsys, path, "", reason)


def test_yaml_alias_bomb_is_refused(tmp_path, capsys):
    lines = ["  x0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    lines += [f"  x{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 9)]
    text = CORRIDOR_TEXT.replace("name: corridor", "name: corridor\nbomb:\n" + "\n".join(lines) + "\nbombed: *a8", 1)
    refused(capsys, write_doc(tmp_path, text), "", f"more than {MAX_VALUES:,} values")


def test_oversized_file_is_refused_before_reading(tmp_path, capsys):
    path = tmp_path / "huge.yaml"
    with path.open("wb") as fh:
        fh.truncate(5 * 1024 * 1024)
    refused(capsys, path, "", "the limit is 4,194,304")


@pytest.mark.parametrize(
    "text, reason",
    [
        (
            "name: x\nworkspace: {bounds: [[0, " + "9" * 400 + "], [0, 1]]}\n",
            "an integer of 400 digits is out of range",
        ),
        ('{"name": "x", "workspace": {"bounds": [[0, ' + "9" * 5001 + "], [0, 1]]}}", "a number has more digits than"),
    ],
)
def test_numbers_too_long_for_python_are_bad_input(tmp_path, capsys, text, reason):
    suffix = "json" if text.startswith("{") else "yaml"
    refused(capsys, write_doc(tmp_path, text, f"long.{suffix}"), "", reason)


def test_every_command_reads_the_whole_problem(tmp_path, capsys):
    """A malformed formula that is not the one planned is refused by every command, as `validate` does."""
    text = CORRIDOR_TEXT.replace("via_beacon: G !wall & F (beacon & F goal)", "via_beacon: G !wall & F (beacon &")
    path = write_doc(tmp_path, text)
    p = str(path)
    for args in (
        ["validate", p],
        ["info", p],
        ["plan", p, "--max-iterations", "1", "-q"],
        ["dfa", "reach", "--problem", p],
        ["steer", p, "--via", "5,5"],
        ["check", p, "plan.json"],
        ["bench", p, "--out", str(tmp_path / "bench"), "-q"],
        ["plot", p, "-o", str(tmp_path / "x.png")],
    ):
        assert main(args) == 2, args
        message = " ".join(capsys.readouterr().err.split())
        assert f"{path}: formulas.via_beacon:" in message and "expected a formula" in message, (args, message)
    assert not (tmp_path / "x.png").exists() and not (tmp_path / "bench").exists()
