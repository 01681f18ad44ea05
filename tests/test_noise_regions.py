"""Regions of the measurement-noise map: only they may reach past the workspace (which stops the edge's risk),
and validate notes the ones that can never take effect."""

from __future__ import annotations

import numpy as np
from helpers import CORRIDOR, corridor_doc, refused, write_doc

from simba_cli.cli import main
from simba_cli.problem.loader import load_problem


def _fixes_in(box) -> dict:
    """The corridor with its beacon's fixes given by a region `sky` (no proposition uses it) of this box."""
    doc = corridor_doc(
        initial_belief__mean=[0.8, 0.8, 0, 0], initial_belief__covariance={"diag": [0.05, 0.05, 0.01, 0.01]}
    )
    doc["regions"]["sky"] = {"box": box}
    doc["measurement_noise"]["regions"][0]["region"] = "sky"
    return doc


def test_only_noise_map_regions_may_leave_the_workspace(tmp_path, capsys):
    """A region only the measurement-noise map uses may reach past the workspace (the sensor covers wherever the
    true state can be); a proposition's region may not."""
    refused(
        capsys,
        write_doc(tmp_path, corridor_doc(regions__goal={"box": [[15, 25], [8, 12]]})),
        "regions.goal",
        "only a region that no proposition uses, only the measurement-noise map, may",
    )
    beyond = write_doc(tmp_path, _fixes_in([[-5, 6], [-5, 6]]), "beyond.yaml")
    assert main(["validate", str(beyond)]) == 0
    assert load_problem(beyond).regions["sky"].pieces[0].vertices.min() == -5.0


def test_a_noise_region_past_the_workspace_edge_stops_the_edge_s_risk(tmp_path):
    """Held at the workspace corner in the good-fix region, a belief's tail beyond the edge is charged every step
    when the region ends at the edge, and hardly at all when it reaches past it."""
    from simba_cli.belief import belief_model, initial_belief, propagate

    risks = []
    for box in ([[0, 6], [0, 6]], [[-5, 6], [-5, 6]]):
        problem = load_problem(write_doc(tmp_path, _fixes_in(box)))
        path = propagate(belief_model(problem), initial_belief(problem), np.zeros(2), steps=40)
        risks.append(float(path.risk[-1]))
    edge, beyond = risks
    assert edge > 10 * beyond and edge > 1e-3


def test_a_noise_region_inside_an_earlier_one_is_noted(tmp_path, capsys):
    doc = corridor_doc()
    doc["regions"]["desk"] = {"box": [[1, 2], [1, 2]]}
    doc["measurement_noise"]["regions"].append({"region": "desk", "R": {"diag": [0.001, 0.001, 0.01, 0.01]}})
    path = write_doc(tmp_path, doc)
    assert main(["validate", str(path)]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "note: measurement_noise.regions[1] (desk) lies inside beacon, listed before it" in out, out
    assert not load_problem(CORRIDOR).notes


def test_a_good_region_too_thin_for_the_gated_rule_is_noted(tmp_path, capsys):
    doc = corridor_doc(regions__beacon={"box": [[0, 6], [0, 0.3]]})
    assert main(["validate", str(write_doc(tmp_path, doc))]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "note: measurement_noise: the gated rule never uses beacon's R" in out and "at most 0.0534" in out, out
    assert main(["validate", str(CORRIDOR)]) == 0 and "never uses" not in capsys.readouterr().out
