"""Plots: PNG and SVG files for 2D and 3D problems, with and without a plan, trees and Monte Carlo paths;
the PNG is read back (matplotlib's reader) and must have the expected size and not be blank."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread
from test_check import CORRIDOR_WAYPOINTS, handmade_plan, steer_through

from simba_cli.belief import belief_model
from simba_cli.planning.check import monte_carlo
from simba_cli.spec.errors import SpecError
from simba_cli.spec.loader import load_problem
from simba_cli.viz import formula_roles, plot_problem, region_roles

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
DRONE_WAYPOINTS = [(50, 50, 14), (10, 10, 14), (10, 10, 1.5), (75, 90, 1.5)]


@pytest.fixture(scope="module")
def corridor():
    return load_problem(PROBLEMS / "corridor.yaml")


@pytest.fixture(scope="module")
def drone():
    return load_problem(PROBLEMS / "drone.yaml")


@pytest.fixture(scope="module")
def drone_plan(drone):
    return plan_for(drone, DRONE_WAYPOINTS)


def plan_for(problem, waypoints):
    controls = steer_through(belief_model(problem), problem.initial.mean, waypoints)
    return handmade_plan(problem, controls, problem.formula())


def assert_picture(path: Path, min_width: int, min_height: int):
    assert path.stat().st_size > 0
    image = imread(path)
    height, width = image.shape[:2]
    assert width >= min_width and height >= min_height
    rgb = np.round(image[..., :3] * 255).astype(np.uint32)
    assert rgb.std() > 10
    colours = (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]
    assert len(np.unique(colours)) > 50


def assert_svg(path: Path):
    text = path.read_text()
    assert text.lstrip().startswith("<?xml") and "<svg" in text and text.rstrip().endswith("</svg>")


def test_roles_from_the_formula(corridor, drone):
    assert formula_roles("G !wall & F goal") == ({"goal"}, {"wall"})
    targets, obstacles = formula_roles(drone.formula("phi6"))
    assert obstacles == {"o"} and {"a", "b"} <= targets
    roles = region_roles(drone, drone.formula("phi6"))
    assert roles == {"a": "target", "b": "target", "c": "measurement", "o": "obstacle"}
    assert region_roles(corridor, corridor.formula("reach"))["beacon"] == "measurement"


@pytest.mark.parametrize("suffix", [".png", ".svg"])
def test_2d_without_and_with_a_plan(tmp_path, corridor, suffix):
    bare = plot_problem(corridor, path=tmp_path / f"bare{suffix}")
    plan = plan_for(corridor, CORRIDOR_WAYPOINTS)
    runs = monte_carlo(corridor, plan, 200, np.random.default_rng(0), keep_paths=30)
    full = plot_problem(corridor, plan, monte_carlo_paths=runs.paths, path=tmp_path / f"plan{suffix}")
    for path in (bare, full):
        if suffix == ".png":
            assert_picture(path, 900, 600)
        else:
            assert_svg(path)
    assert full.stat().st_size > bare.stat().st_size
    assert not list(tmp_path.glob(".*.tmp"))


@pytest.mark.parametrize("suffix", [".png", ".svg"])
def test_3d_top_and_side_views(tmp_path, drone, drone_plan, suffix):
    bare = plot_problem(drone, path=tmp_path / f"bare{suffix}")
    plan = drone_plan
    full = plot_problem(drone, plan, path=tmp_path / f"plan{suffix}")
    side = plot_problem(drone, plan, view="side", path=tmp_path / f"side{suffix}")
    if suffix == ".png":
        assert_picture(bare, 1600, 600)
        assert_picture(full, 1600, 600)
        assert_picture(side, 900, 600)
        assert imread(full).shape[1] > imread(side).shape[1]
    else:
        for path in (bare, full, side):
            assert_svg(path)


def test_tree_overlay_and_pdf(tmp_path, corridor):
    plan = plan_for(corridor, CORRIDOR_WAYPOINTS)
    means = np.array([s["nominal_state"] for s in plan["steps"]])
    tree = {"belief_tree": {"mean": means.tolist(), "parent": [-1] + list(range(len(means) - 1))},
            "guide_path": means[::3, :2].tolist()}
    png = plot_problem(corridor, plan, tree=tree, path=tmp_path / "tree.png")
    assert_picture(png, 900, 600)
    pdf = plot_problem(corridor, plan, tree=tree, path=tmp_path / "tree.pdf")
    assert pdf.read_bytes().startswith(b"%PDF")


def test_planner_tree_export(tmp_path, corridor):
    """The trees as `simba plan --tree` writes them (PlanResult.export_trees through JSON)."""
    import json

    from simba_cli.io.plan import plan_document
    from simba_cli.planning import plan

    result = plan(corridor, corridor.formula("reach"), seed=1, max_iterations=50)
    tree = json.loads(json.dumps(result.export_trees()))
    assert tree["belief_tree"]["size"] > 1
    png = plot_problem(corridor, plan_document(result, corridor), tree=tree, path=tmp_path / "trees.png")
    assert_picture(png, 900, 600)


def test_bad_suffix_and_view_are_refused(tmp_path, corridor):
    with pytest.raises(SpecError):
        plot_problem(corridor, path=tmp_path / "figure.bmp")
    with pytest.raises(SpecError):
        plot_problem(corridor, view="side", path=tmp_path / "figure.png")
    assert not list(tmp_path.iterdir())
