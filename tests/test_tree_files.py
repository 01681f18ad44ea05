"""Tree files given to plot: garbled ones, another problem's trees and files that are not trees are refused."""

from __future__ import annotations

from helpers import CORRIDOR, corridor_doc, write_doc

from simba_cli.cli import main


def test_garbled_tree_files_are_refused(tmp_path, capsys):
    tree = tmp_path / "tree.json"
    tree.write_bytes(b"\xff\xfe garbage")
    assert main(["plot", str(CORRIDOR), "--tree", str(tree), "-o", str(tmp_path / "x.png")]) == 2
    assert f"{tree}: not UTF-8 text" in capsys.readouterr().err
    tree.write_text("[1, 2]")
    assert main(["plot", str(CORRIDOR), "--tree", str(tree), "-o", str(tmp_path / "x.png")]) == 2
    assert "must hold a JSON object" in capsys.readouterr().err


def test_a_tree_file_of_another_problem_is_refused_by_plot(tmp_path, capsys):
    """plan --tree records the problem file's hash; plot refuses another problem's tree, a tree whose vertices
    do not fit the problem, and a file that is not a tree."""
    import json

    corridor = write_doc(tmp_path, corridor_doc(), "corridor.yaml")
    plan_file, tree_file = tmp_path / "plan.json", tmp_path / "tree.json"
    assert main(["plan", str(corridor), "--seed", "1", "-o", str(plan_file), "--tree", str(tree_file), "-q"]) == 0
    capsys.readouterr()
    other = write_doc(tmp_path, corridor_doc(name="corridor_b", regions__goal={"box": [[15, 19], [9, 12]]}), "b.yaml")
    assert main(["plot", str(other), "--tree", str(tree_file), "-o", str(tmp_path / "x.png")]) == 2
    assert "holds the trees of another problem file" in " ".join(capsys.readouterr().err.split())
    tree = json.loads(tree_file.read_text())
    tree.pop("problem_sha256")
    tree["belief_tree"]["mean"] = [row[:2] for row in tree["belief_tree"]["mean"]]
    bent = tmp_path / "bent.json"
    bent.write_text(json.dumps(tree))
    assert main(["plot", str(corridor), "--tree", str(bent), "-o", str(tmp_path / "x.png")]) == 2
    assert "belief_tree: is not a tree of this problem" in " ".join(capsys.readouterr().err.split())
    assert main(["plot", str(corridor), str(plan_file), "--tree", str(plan_file), "-o", str(tmp_path / "x.png")]) == 2
    assert "is not a tree file" in " ".join(capsys.readouterr().err.split())
    assert main(["plot", str(corridor), str(plan_file), "--tree", str(tree_file), "-o", str(tmp_path / "x.png")]) == 0
