"""Plots: PNG and SVG files for 2D and 3D problems, with and without a plan, trees and Monte Carlo paths;
the PNG is read back (matplotlib's reader) and must have the expected size and not be blank."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from helpers import DRONE_WAYPOINTS, ROOT, waypoint_plan
from matplotlib.image import imread

from simba_cli.check import monte_carlo
from simba_cli.errors import SpecError
from simba_cli.io.plan import load_plan, plan_document, stored_plan
from simba_cli.logic import formula_roles
from simba_cli.problem import load_problem
from simba_cli.viz import draw_problem, plot_problem, region_roles


@pytest.fixture(scope="module")
def drone_plan(drone):
    return stored_plan(drone, waypoint_plan(drone, DRONE_WAYPOINTS))


@pytest.fixture
def corridor_stored(corridor, corridor_plan):
    return stored_plan(corridor, corridor_plan)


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
    jammed = load_problem(ROOT / "tests" / "data" / "unseen" / "uav_survey.yaml")
    assert region_roles(jammed, "G !nofly & F survey")["jammer"] == "degraded"


@pytest.mark.parametrize("suffix", [".png", ".svg"])
def test_2d_without_and_with_a_plan(tmp_path, corridor, corridor_stored, suffix):
    bare = plot_problem(corridor, path=tmp_path / f"bare{suffix}")
    full = plot_problem(corridor, corridor_stored, path=tmp_path / f"plan{suffix}")
    for path in (bare, full):
        if suffix == ".png":
            assert_picture(path, 900, 600)
        else:
            assert_svg(path)
    assert full.stat().st_size > bare.stat().st_size
    assert not list(tmp_path.glob(".*.tmp"))


@pytest.mark.parametrize("suffix", [".png", ".svg"])
def test_2d_with_monte_carlo_paths(tmp_path, corridor, corridor_stored, suffix):
    plain = plot_problem(corridor, corridor_stored, path=tmp_path / f"plan{suffix}")
    runs = monte_carlo(corridor, corridor_stored, 200, np.random.default_rng(0), keep_paths=30)
    assert runs.paths.shape == (30, len(corridor_stored.means), 2)
    full = plot_problem(corridor, corridor_stored, monte_carlo_paths=runs.paths, path=tmp_path / f"mc{suffix}")
    if suffix == ".png":
        assert_picture(full, 900, 600)
    else:
        assert_svg(full)
    assert full.stat().st_size > plain.stat().st_size


def test_the_figure_draws_the_stored_plan(corridor, corridor_stored):
    """The nominal path drawn is the stored plan's means: one line segment per step."""
    from matplotlib.collections import LineCollection

    fig = draw_problem(corridor, corridor_stored)
    (ax,) = fig.axes
    xy = corridor_stored.means[:, :2]
    want = np.stack([xy[:-1], xy[1:]], axis=1)
    drawn = [np.asarray(c.get_segments()) for c in ax.collections if isinstance(c, LineCollection)]
    assert any(seg.shape == want.shape and np.allclose(seg, want) for seg in drawn)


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


def test_tree_overlay_and_pdf(tmp_path, corridor, corridor_stored):
    plan = corridor_stored
    means = plan.means
    tree = {
        "belief_tree": {"mean": means.tolist(), "parent": [-1] + list(range(len(means) - 1))},
        "guide_path": means[::3, :2].tolist(),
    }
    png = plot_problem(corridor, plan, tree=tree, path=tmp_path / "tree.png")
    assert_picture(png, 900, 600)
    pdf = plot_problem(corridor, plan, tree=tree, path=tmp_path / "tree.pdf")
    assert pdf.read_bytes().startswith(b"%PDF")


def test_planner_tree_export(tmp_path, corridor):
    """The trees as `simba plan --tree` writes them (PlanResult.export_trees through JSON)."""
    from simba_cli.io.plan import write_plan
    from simba_cli.planning import plan

    result = plan(corridor, corridor.formula("reach"), seed=1, max_iterations=50)
    tree = json.loads(json.dumps(result.export_trees()))
    assert tree["belief_tree"]["size"] > 1
    stored = stored_plan(corridor, plan_document(result, corridor))
    png = plot_problem(corridor, stored, tree=tree, path=tmp_path / "trees.png")
    assert_picture(png, 900, 600)
    # the plan file read back with load_plan draws the same picture
    from_file = load_plan(write_plan(result, corridor, tmp_path / "plan.json"), corridor)
    again = plot_problem(corridor, from_file, tree=tree, path=tmp_path / "again.png")
    np.testing.assert_array_equal(imread(again), imread(png))


def test_bad_suffix_and_view_are_refused(tmp_path, corridor):
    with pytest.raises(SpecError):
        plot_problem(corridor, path=tmp_path / "figure.bmp")
    with pytest.raises(SpecError):
        plot_problem(corridor, view="side", path=tmp_path / "figure.png")
    assert not list(tmp_path.iterdir())
