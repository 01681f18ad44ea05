"""Leads: what the search layers follow. The task lead is the paper's task plan T, the shortest accepting run on
the pruned DFA under the feasibility weights of eq. (9) (section III.B), recomputed every iteration; it says
which DFA states a tree grows from (drawn by weight), which transition each should make next, and which
regions that transition needs. The grid lead of the abs-based baseline lives in `grid.py`; both implement
`Lead`, the interface the planner's loop follows."""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar, Protocol, runtime_checkable

import numpy as np

from simba_cli.planning.sampling import GuidedSampler, necessary_regions
from simba_cli.planning.search import BeliefSearch
from simba_cli.planning.space import SearchSpace
from simba_cli.planning.task import state_weights, task_plan
from simba_cli.planning.tree import HybridTree

if TYPE_CHECKING:
    from simba_cli.planning.guide import Guide  # guide.py imports this module (a guide follows a task lead)


@runtime_checkable
class Lead(Protocol):
    """What the belief search follows (section III.B): each iteration `update` recomputes it from the belief tree,
    `select` chooses a batch's parent vertices and samples, and `added` hears of the new vertices. `plan` is the
    sequence of DFA states it runs through and `successor` the next one per state; `guides` says whether the lead
    is a guide itself (then `found`: it reaches acceptance), so that a run without a guide layer still reports it."""

    guides: ClassVar[bool]

    def __init__(self, space: SearchSpace) -> None: ...

    @property
    def plan(self) -> list[int]: ...

    @property
    def found(self) -> bool: ...

    def update(self, search: BeliefSearch) -> bool:
        """Recompute the lead; True when what follows it (the guide) must be rebuilt."""
        ...

    def select(
        self, search: BeliefSearch, sampler: GuidedSampler, guide: Guide | None, k: int, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """k (parent vertex, sample) pairs for the next batch of extensions."""
        ...

    def added(self, tree: HybridTree, vids) -> None:
        """Record the vertices just added to the belief tree."""
        ...

    def successor(self) -> np.ndarray:
        """The next DFA state along the lead, per DFA state (-1 where it does not continue)."""
        ...


def plan_successor(plan: list[int], states: int) -> np.ndarray:
    """The next state along a sequence of DFA states, per DFA state (-1 where the sequence does not continue)."""
    nxt = np.full(states, -1, dtype=np.intp)
    for a, b in zip(plan, plan[1:], strict=False):
        nxt[a] = b
    return nxt


class TaskLead:
    """The task plan T of one run (a `Lead`): which DFA states the trees grow from and where their samples go. It
    is no guide itself: the SiMBA guide layer (`guide.Guide`) follows it."""

    guides: ClassVar[bool] = False
    found = False

    def __init__(self, space: SearchSpace):
        self.space = space
        self.plan: list[int] = []
        self._targets: dict[tuple[int, int], list] = {}

    def update(self, search: BeliefSearch) -> bool:
        """Recompute T from the belief tree's coverage and selections (eq. (9)); True if it changed."""
        space = self.space
        assert space.q0 is not None, "the loop runs only from a start whose label the formula allows"
        weights = state_weights(space.graph.nodes, search.tree.coverage(), search.numsel, space.distance)
        plan = task_plan(space.graph, int(space.q0), set(space.dfa.accepting), weights) or []
        changed = plan != self.plan
        self.plan = plan
        return changed

    def successor(self) -> np.ndarray:
        """The next state of T per DFA state (-1 where T does not continue)."""
        return plan_successor(self.plan, self.space.dfa.num_states)

    def allowed(self) -> np.ndarray:
        """(states, states) bool: the DFA moves a tree that follows T may make: stay, take T's next transition,
        or move to another state no farther from acceptance. A sideways move is needed where the symbols of T's
        transition cannot follow the current state's symbols in one step: from `!a` (surely outside a) to
        `a` (surely inside) a belief passes states where neither holds, which some formulas read (e.g. the
        drone's G (a -> G !c) must then keep out of c)."""
        space = self.space
        states = space.dfa.num_states
        distance = np.array([space.distance_of(q) for q in range(states)])
        ok = distance[None, :] <= distance[:, None]
        ok[np.arange(states), self.successor().clip(0)] |= self.successor() >= 0
        ok[np.arange(states), np.arange(states)] = True
        if space.dfa.sink is not None:
            ok[:, space.dfa.sink] = False
        return ok

    def targets(self, q: int) -> list:
        """The regions every symbol of T's next transition from q is inside (empty at its end)."""
        nxt = int(self.successor()[q])
        key = (int(q), nxt)
        if key not in self._targets:
            self._targets[key] = necessary_regions(self.space.dfa, self.space.problem, q, nxt) if nxt >= 0 else []
        return self._targets[key]

    def select_states(self, tree: HybridTree, numsel: dict[int, int], k: int, rng: np.random.Generator) -> np.ndarray:
        """k states of T that hold vertices of `tree`, drawn with probability proportional to w(q) (eq. (9));
        counts the draws in numsel."""
        held = [q for q in self.plan if tree.count(q) > 0]
        weights = state_weights(held, tree.coverage(), numsel, self.space.distance)
        p = np.array([weights[q] for q in held])
        chosen = np.asarray(held)[rng.choice(len(held), size=k, p=p / p.sum())]
        for q in chosen.tolist():
            numsel[q] = numsel.get(q, 0) + 1
        return chosen

    def select(
        self, search: BeliefSearch, sampler: GuidedSampler, guide: Guide | None, k: int, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """k (parent vertex, sample) pairs for the belief search: states of T drawn by weight, samples near the
        guide's segment of each (if there is a guide), in its target regions or uniform, and for each the
        nearest vertex of its state within the sample's covariance and risk levels."""
        tree = search.tree
        qs = self.select_states(tree, search.numsel, k, rng)
        segments = [guide.segments.get(int(q)) if guide is not None else None for q in qs]
        points = sampler.sample(k, segments, [self.targets(int(q)) for q in qs])
        return tree.nearest_batch(qs, points, sampler.levels(k), search.risk_levels(k)), points

    def added(self, tree: HybridTree, vids) -> None:
        """New vertices need no bookkeeping here (the tree counts its own coverage)."""
