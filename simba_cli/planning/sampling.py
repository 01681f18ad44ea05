"""Samples of the belief search (section III.C-III.D): near the guide segment with probability pr, in the
target region of the next task-plan transition with the goal bias, else uniform; each with a covariance level
that limits which vertices the nearest-vertex choice may extend (`tree.nearest_within`)."""

from __future__ import annotations

import numpy as np

from simba_cli.problem.compiled import Region

REGION_TRIES = 8


def uniform_in_box(rng: np.random.Generator, box: np.ndarray, k: int) -> np.ndarray:
    """k points uniform in an axis-aligned box (d x 2)."""
    return box[:, 0] + rng.random((k, len(box))) * (box[:, 1] - box[:, 0])


def sample_in_region(rng: np.random.Generator, region: Region, workspace: np.ndarray) -> np.ndarray:
    """A point of `region` (rejection sampling in a random piece's bounding box, clipped to the workspace)."""
    point = None
    for _ in range(REGION_TRIES):
        piece = region.pieces[int(rng.integers(len(region.pieces)))]
        box = np.stack([piece.vertices.min(axis=0), piece.vertices.max(axis=0)], axis=1)
        box = np.stack([np.maximum(box[:, 0], workspace[:, 0]), np.minimum(box[:, 1], workspace[:, 1])], axis=1)
        point = uniform_in_box(rng, box, 1)[0]
        if piece.contains(point[None])[0]:
            return point
    assert point is not None, "REGION_TRIES >= 1, so a point was drawn"
    return point


def biased_levels(rng: np.random.Generator, k: int, d: int, probability: float) -> np.ndarray:
    """k rows of d levels for the nearest-vertex choice: with `probability` a row of independent uniforms in
    [0, 1], else NaN (any vertex) -> (k, d)."""
    level = rng.random((k, d))
    use = rng.random(k) < probability
    return np.where(use[:, None], level, np.nan)


def necessary_regions(dfa, problem, q: int, target: int) -> list[Region]:
    """Regions of the inside atoms every symbol that moves the DFA from q to `target` holds (`Dfa.necessary_atoms`:
    the places a sample must reach for that transition); empty if none is forced."""
    return [
        problem.regions[problem.propositions[atom.name].region]
        for atom in dfa.necessary_atoms(q, lambda r: r == target)
        if atom.inside
    ]


class GuidedSampler:
    """Draws the samples of one planner run; holds the guided radius d and its growth counter, and the trust in
    the guide: the factor on pr that `stalled` shrinks and `progressed` restores."""

    def __init__(self, rng: np.random.Generator, workspace: np.ndarray, options):
        self.rng = rng
        self.workspace = workspace
        self.options = options
        self.radius = options.guide_radius
        self.guided = 0
        self.trust = 1.0

    @property
    def bias(self) -> float:
        """The chance that a sample with a guide segment is drawn near it: pr times the trust in the guide."""
        return self.options.bias_probability * self.trust

    def stalled(self) -> None:
        """An iteration's belief search brought no vertex closer to acceptance: trust the guide `bias_decay`
        times less, so a guide that leads the search astray gives way to uniform samples."""
        self.trust *= self.options.bias_decay

    def progressed(self) -> None:
        """A vertex came closer to acceptance: full trust in the guide again."""
        self.trust = 1.0

    def reset_radius(self) -> None:
        """d back to its start (the guide was rebuilt)."""
        self.radius = self.options.guide_radius
        self.guided = 0

    def levels(self, k: int) -> np.ndarray:
        """Each sample's covariance levels per workspace axis for the nearest-vertex choice
        (`tree.nearest_within`): `biased_levels` with probability `covariance_bias` -> (k, d)."""
        return biased_levels(self.rng, k, len(self.workspace), self.options.covariance_bias)

    def sample(self, k: int, segments: list[np.ndarray | None], targets: list[list[Region]]) -> np.ndarray:
        """k sample positions; row r may use guide points `segments[r]` and goal regions `targets[r]`."""
        o, rng = self.options, self.rng
        out = uniform_in_box(rng, self.workspace, k)
        for r in range(k):
            seg = segments[r]
            if seg is not None and len(seg) and rng.random() < self.bias:
                centre = seg[int(rng.integers(len(seg)))]
                box = np.stack([centre - self.radius, centre + self.radius], axis=1)
                out[r] = np.clip(uniform_in_box(rng, box, 1)[0], self.workspace[:, 0], self.workspace[:, 1])
                self.guided += 1
                if self.guided % o.guide_radius_every == 0:
                    self.radius += o.guide_radius_growth
            elif targets[r] and rng.random() < o.goal_bias:
                region = targets[r][int(rng.integers(len(targets[r])))]
                out[r] = sample_in_region(rng, region, self.workspace)
        return out
