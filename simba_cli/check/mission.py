"""The certified mission bound: a lower bound on P(the executed trace satisfies the formula) for a plan
(docs/mission.md has the theorem and its execution model).

The formula in negation normal form is monotone in its belief atoms, so a run satisfies it whenever, at every
step k, the atoms J_k of some symbol trace J_0 .. J_N that the DFA accepts hold at the true state x_k (J_k a
subset of the plan's label L_k). Each relied-on atom's failure at x_k is covered by Gaussian interval events
of the region rows a_j^T x_k: a region atom fails only if x_k leaves its best piece (one of the piece's
half-spaces is violated); an outside atom only if x_k is in some piece, covered by the piece's least likely
kept half-space or slab, or by the piece itself, bounded by its least likely pair of those. The union of the
covers is bounded by Hunter's inequality, P(U E_i) <= sum_i P(E_i) - sum over the edges of a spanning forest of
P(E_i and E_j), the forest chaining each cover over consecutive steps: consecutive true states are strongly
correlated, and their joint is exact (Cov(x_k+1, x_k) = A Sigma_k + F Lambda_k). The gated rule's risk before
the last relied-on step is added, as in its Theorem 1. The trace J is a shortest path over (step, DFA state),
first with Boole's costs and then with the chains' terms; any accepted trace gives a valid bound, the choice
only tightens it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.special import ndtr

from simba_cli.belief import belief_model, label_risk
from simba_cli.belief.chance import PAIR_ROUNDING, bivariate_normal_cdf
from simba_cli.belief.model import BeliefModel
from simba_cli.check.verify import Verification
from simba_cli.logic import build_dfa
from simba_cli.logic.dfa import Dfa
from simba_cli.problem.compiled import Atom, Problem

NEGLIGIBLE = 1e-15
"""An atom whose failure bound at a step is below this is always relied on there (monotonicity: relying on more
atoms never loses acceptance), so the trace search only decides among the atoms that cost something."""

MOST_CHOICES = 10
"""At most 2**MOST_CHOICES subsets of a step's costly atoms are weighed; beyond that the cheapest are relied on."""

REFINEMENTS = 2
"""Passes of the trace search with Hunter's marginal costs after the first with Boole's."""


@dataclass(frozen=True)
class MissionBound:
    """A certified lower bound on the chance that the executed trace satisfies the formula: `probability` = 1 -
    `failure` - `risk`, with `failure` Hunter's bound on the union of the relied-on literals' failures in the
    plan's Gaussian model (`boole`: the same union by Boole's bound, never smaller) and `risk` the gated rule's
    charges before the last relied-on step. `relied` the (step, literal) pairs, `failures` each relied-on
    literal's share of Boole's sum, `last_step` the last step the bound reads; `rule` the noise rule, whose
    execution model the bound is for."""

    probability: float
    failure: float
    boole: float
    risk: float
    relied: tuple[tuple[int, str], ...] = field(repr=False)
    failures: dict[str, float] = field(repr=False)
    last_step: int
    rule: str

    @property
    def boole_probability(self) -> float:
        return max(0.0, 1.0 - self.boole - self.risk)

    def to_dict(self, target: float | None = None) -> dict:
        return {
            "probability": self.probability,
            "target": target,
            "failure": self.failure,
            "boole": self.boole,
            "risk": self.risk,
            "last_step": self.last_step,
            "rule": self.rule,
            "relied": len(self.relied),
            "failures": dict(self.failures),
        }


@dataclass(frozen=True, eq=False)
class _Events:
    """The Gaussian events the atoms' failures are covered by.

    A key is an interval of one region row's standardized position a_j^T x: {a_j^T x > b_j} (a violated
    half-space), {a_j^T x <= b_j} (a kept one) or the slab between two opposite faces of one piece; `row`
    (keys,) each key's row, `low` and `high` (steps, keys) its standardized interval per step, `probability`
    (steps, keys) its exact model probability. A slot covers one part of one atom's failure (a half-space of a
    region atom's best piece, or a piece of an outside atom's region): `slot_atom` (slots,) its atom;
    `slot_members` (slots, most) the keys whose intersection is its event (-1 pads), or where `slot_varying`,
    the event is its first `slot_key` at each step instead; `slot_key` (steps, slots, 2) the one or two keys
    (-1: none) containing the event whose intersection bounds its probability best (both -1 where the slot is
    not part of the failure), and `slot_probability` (steps, slots) that bound. The slots of one `slot_group`
    are alternative covers of the same part (the bound takes the better). `position` (steps, d, d) and `cross`
    (steps - 1, d, d) = Cov(x_k+1, x_k) are the position covariances of the keys' correlations, with `normals`
    the rows' normals and `sd` (steps, rows) their deviations."""

    row: np.ndarray
    low: np.ndarray
    high: np.ndarray
    probability: np.ndarray
    slot_atom: np.ndarray
    slot_members: np.ndarray
    slot_varying: np.ndarray
    slot_group: np.ndarray
    slot_key: np.ndarray
    slot_probability: np.ndarray
    normals: np.ndarray
    position: np.ndarray
    cross: np.ndarray
    sd: np.ndarray

    def per_atom(self, values: np.ndarray, atoms: int) -> np.ndarray:
        """Slot values (steps, slots) summed per atom: (steps, atoms)."""
        out = np.zeros((len(values), atoms))
        np.add.at(out.T, self.slot_atom, values.T)
        return out

    def joint(self, k: np.ndarray, first: np.ndarray, second: np.ndarray, lag: int) -> np.ndarray:
        """P(key `first` at step k and key `second` at step k + lag), lag 0 or 1, to bivariate rounding (callers
        allow RECTANGLE_ROUNDING)."""
        r1, r2 = self.row[first], self.row[second]
        covariance = self.position[k] if lag == 0 else self.cross[k]
        value = np.einsum("ei,eij,ej->e", self.normals[r2], covariance, self.normals[r1])
        scale = self.sd[k, r1] * self.sd[k + lag, r2]
        with np.errstate(divide="ignore", invalid="ignore"):
            rho = np.clip(np.where(scale > 0.0, value / np.where(scale > 0.0, scale, 1.0), 0.0), -1.0, 1.0)
        return _rectangle(
            self.low[k, first], self.high[k, first], self.low[k + lag, second], self.high[k + lag, second], rho
        )

    def increments(self, active: np.ndarray) -> np.ndarray:
        """Per active (step, slot) an upper bound on what its event adds to the union: P(E_k) where the slot was
        not active at k - 1, else on P(E_k \\ E_k-1) (Hunter's chain term). E_k-1 is the intersection of the
        slot's member keys C at k - 1, so E_k \\ E_k-1 lies in the union over C of (E_k and not C_k-1), and each
        of those in (D_k and not C_k-1) for every key D containing E_k (one of `slot_key`, or C if it is a member
        at k): P <= sum over C of min(P(not C_k-1), min over D of P(D_k) - P(D_k and C_k-1))."""
        out = np.where(active, self.slot_probability, 0.0)
        k, s = np.nonzero(active[:-1] & active[1:])
        if not len(k):
            return out
        varying = self.slot_varying[s]
        members = self.slot_members[s]  # (E, most)
        members[varying] = -1
        members[varying, 0] = self.slot_key[k[varying], s[varying], 0]
        real = members >= 0
        earlier = np.maximum(members, 0)
        term = np.where(real, 1.0 - self.probability[k[:, None], earlier], 0.0)  # P(not C_k-1): always a bound
        entry, member = np.nonzero(real & (term > NEGLIGIBLE))
        later_key = self.slot_key[k[entry] + 1, s[entry]]  # (W, 2): the keys containing E_k
        still = ~varying[entry] | (later_key[:, 0] == members[entry, member])
        options = np.stack([later_key[:, 0], later_key[:, 1], np.where(still, members[entry, member], -1)], axis=1)
        row, column = np.nonzero(options >= 0)
        if len(row):
            e, d = entry[row], options[row, column]
            c = earlier[e, member[row]]
            later = self.probability[k[e] + 1, d]
            # a key less likely than the rounding allowance leaves the joint below 0 after it: its term is P(D_k)
            both = np.zeros(len(e))
            needed = np.flatnonzero(later >= RECTANGLE_ROUNDING / 2)
            both[needed] = self.joint(k[e[needed]], c[needed], d[needed], 1) - RECTANGLE_ROUNDING
            np.minimum.at(term, (e, member[row]), later - np.maximum(both, 0.0))
        total = np.maximum(term, 0.0).sum(axis=1)
        out[k + 1, s] = np.minimum(out[k + 1, s], total)
        return out


RECTANGLE_ROUNDING = 4.0 * PAIR_ROUNDING
"""Allowed for the rounding of a rectangle probability (up to four bivariate terms)."""


def _rectangle(l1, h1, l2, h2, rho) -> np.ndarray:
    """P(l1 < X <= h1, l2 < Y <= h2) for standard normals of correlation rho, elementwise: one orthant term where
    both intervals are upper or both lower half-lines, else inclusion-exclusion over four."""
    upper = np.isposinf(h1) & np.isposinf(h2)
    lower = np.isneginf(l1) & np.isneginf(l2)
    general = ~upper & ~lower
    out = np.zeros(np.shape(l1))
    out[upper] = bivariate_normal_cdf(-l1[upper], -l2[upper], rho[upper])
    out[lower] = bivariate_normal_cdf(h1[lower], h2[lower], rho[lower])
    if general.any():
        l1, h1, l2, h2, r = l1[general], h1[general], l2[general], h2[general], rho[general]
        out[general] = (
            bivariate_normal_cdf(h1, h2, r)
            - bivariate_normal_cdf(l1, h2, r)
            - bivariate_normal_cdf(h1, l2, r)
            + bivariate_normal_cdf(l1, l2, r)
        )
    return np.maximum(out, 0.0)


def mission_bound(
    problem: Problem, formula: str, verification: Verification, model: BeliefModel | None = None
) -> MissionBound:
    """The certified lower bound on P(the executed trace satisfies `formula`) for an accepting `verification`
    of a plan on `problem` (docs/mission.md): Hunter's bound on the relied-on literals' failures plus the
    gated rule's risk, for the trace of relied-on literals that makes it smallest among those tried. `model`:
    the problem's belief model, if the caller has it (it must follow the verification's noise rule)."""
    if model is None or model.noise.rule != verification.noise_rule:
        model = belief_model(problem.with_noise_rule(verification.noise_rule))
    dfa = build_dfa(formula)
    atoms = len(dfa.atoms)
    events = _events(model, dfa.atoms, verification)
    available = np.array(
        [[atom in symbol for atom in dfa.atoms] for symbol in verification.symbols], dtype=bool
    ).reshape(len(verification.symbols), atoms)
    before = label_risk(model, verification.risk[0], verification.risk)
    risk = np.zeros(len(available)) if before is None else np.asarray(before, dtype=float)
    present = events.slot_key[..., 0] >= 0
    single = np.where(present, events.slot_probability, 0.0)
    boole_cost = events.per_atom(single, atoms)
    best: tuple[float, float, np.ndarray, float, np.ndarray] | None = None
    cost = boole_cost
    previous: np.ndarray | None = None
    for _ in range(1 + REFINEMENTS):
        chosen = _cheapest_trace(dfa, available, cost, risk)
        if previous is not None and np.array_equal(chosen, previous):
            break
        previous = chosen
        active = present & chosen[:, events.slot_atom]
        added = events.increments(active)
        totals = added.sum(axis=0)
        kept = _best_of_groups(events.slot_group, totals)
        floor = _best_of_groups(events.slot_group, (single * active).sum(axis=0))
        boole = float((single * active)[:, floor].sum())
        failure = min(float(totals[kept].sum()), boole)
        # each group counts its best cover; the others' slots leave the costs of the next pass
        added = added * kept
        used = np.flatnonzero(chosen.any(axis=1))
        charged = float(risk[used[-1]]) if len(used) else 0.0
        if best is None or failure + charged < best[0] + best[3]:
            best = (failure, boole, chosen, charged, events.per_atom(single * kept, atoms))
        # the next pass prices each slot's event at what it adds after the same slot one step earlier
        cost = events.per_atom(np.where(active, added, single * kept), atoms)
    assert best is not None, "the loop runs at least once"
    failure, boole, chosen, charged, spent = best
    steps, which = np.nonzero(chosen)
    shares: dict[str, float] = {}
    for k, i in zip(steps.tolist(), which.tolist(), strict=True):
        name = str(dfa.atoms[i])
        shares[name] = shares.get(name, 0.0) + float(spent[k, i])
    return MissionBound(
        probability=max(0.0, 1.0 - failure - charged),
        failure=failure,
        boole=boole,
        risk=charged,
        relied=tuple((int(k), str(dfa.atoms[i])) for k, i in zip(steps, which, strict=True)),
        failures=shares,
        last_step=int(steps.max()) if len(steps) else 0,
        rule=model.noise.rule,
    )


def _events(model: BeliefModel, atoms: tuple[Atom, ...], verification: Verification) -> _Events:
    """The keys and slots of each atom at each step of the plan (see `_Events`), from its nominal means and
    Sigma + Lambda. A region atom fails only if the state leaves its best piece: some half-space of that piece
    is violated (a slot per half-space). An outside atom fails only if the state is in some piece (a slot per
    piece): then it is in the piece's least likely kept half-space or slab, and in that one's intersection with
    another, whichever of the two is less likely (a 2D box is the intersection of its two slabs)."""
    regions = model.regions
    pos = model.position
    means = verification.means[:, pos]
    position = (verification.Sigma + verification.Lambda)[:, pos[:, None], pos]
    steps, rows = len(means), len(regions.b)
    d = len(pos)
    sd = np.sqrt(np.maximum(position.reshape(steps, d * d) @ regions.quadratic, 0.0))
    margin = regions.b - means @ regions.A.T
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(sd > 0.0, margin / np.where(sd > 0.0, sd, 1.0), np.where(margin >= 0.0, np.inf, -np.inf))
    slabs = model.pairs.rows[model.pairs.opposite]
    every = np.arange(rows)
    row = np.concatenate([every, every, slabs[:, 0]])
    inf = np.full((steps, rows), np.inf)
    low = np.concatenate([z, -inf, -z[:, slabs[:, 1]]], axis=1)
    high = np.concatenate([inf, z, z[:, slabs[:, 0]]], axis=1)
    probability = _interval(low, high)
    # the true state's deviation from the nominal is e + d (estimation error and estimate deviation, which the
    # Kalman filter keeps uncorrelated) and x_k+1 - x_check_k+1 = A (x_k - x_check_k) - B K d_k + w_k
    dyn = model.dynamics
    cross = (dyn.A @ verification.Sigma[:-1] + dyn.F @ verification.Lambda[:-1])[:, pos[:, None], pos]
    events = _Events(
        row=row,
        low=low,
        high=high,
        probability=probability,
        slot_atom=np.zeros(0, dtype=np.intp),
        slot_members=np.zeros((0, 1), dtype=np.intp),
        slot_varying=np.zeros(0, dtype=bool),
        slot_group=np.zeros(0, dtype=np.intp),
        slot_key=np.zeros((steps, 0, 2), dtype=np.intp),
        slot_probability=np.zeros((steps, 0)),
        normals=regions.A,
        position=position,
        cross=cross,
        sd=sd,
    )
    starts = np.append(regions.piece_starts, rows)
    region_starts = np.append(regions.region_starts, len(regions.piece_starts))
    index = {name: i for i, name in enumerate(model.propositions)}
    slab_piece = regions.row_piece[slabs[:, 0]] if len(slabs) else np.zeros(0, dtype=np.intp)
    everywhere = np.arange(steps)
    slot_atom: list[int] = []
    slot_members: list[list[int]] = []
    slot_varying: list[bool] = []
    slot_group: list[int] = []
    slot_key: list[np.ndarray] = []
    slot_probability: list[np.ndarray] = []
    for a, atom in enumerate(atoms):
        r = int(model.proposition_region[index[atom.name]])
        pieces = range(int(region_starts[r]), int(region_starts[r + 1]))
        if atom.inside:
            spent = np.stack([probability[:, starts[p] : starts[p + 1]].sum(axis=1) for p in pieces], axis=1)
            best = np.asarray(pieces)[np.argmin(spent, axis=1)]
            for p in pieces:
                for j in range(int(starts[p]), int(starts[p + 1])):
                    key = np.full((steps, 2), -1)
                    key[best == p, 0] = j
                    slot_atom.append(a)
                    slot_members.append([j])
                    slot_varying.append(False)
                    slot_group.append(len(set(slot_group)))
                    slot_key.append(key)
                    slot_probability.append(np.where(best == p, probability[:, j], 0.0))
        else:
            for p in pieces:
                candidates = np.concatenate(
                    [rows + np.arange(starts[p], starts[p + 1]), 2 * rows + np.flatnonzero(slab_piece == p)]
                )
                first = candidates[np.argmin(probability[:, candidates], axis=1)]
                key = np.stack([first, np.full(steps, -1)], axis=1)
                value = probability[everywhere, first]
                # one cover: the least likely key alone at each step, chained across steps whichever it is
                group = len(set(slot_group))
                slot_atom.append(a)
                slot_members.append([])
                slot_varying.append(True)
                slot_group.append(group)
                slot_key.append(key.copy())
                slot_probability.append(value.copy())
                # the other: the piece itself, its probability bounded by the best pair of keys containing it
                _pair_cover(events, regions.A, first, candidates, value, key)
                slot_atom.append(a)
                slot_members.append(list(rows + np.arange(starts[p], starts[p + 1])))
                slot_varying.append(False)
                slot_group.append(group)
                slot_key.append(key)
                slot_probability.append(np.minimum(value, 1.0))
    return replace(
        events,
        slot_atom=np.array(slot_atom, dtype=np.intp),
        slot_members=_padded(slot_members),
        slot_varying=np.array(slot_varying, dtype=bool),
        slot_group=np.array(slot_group, dtype=np.intp),
        slot_key=np.stack(slot_key, axis=1) if slot_key else events.slot_key,
        slot_probability=np.stack(slot_probability, axis=1) if slot_probability else events.slot_probability,
    )


def _pair_cover(
    events: _Events, normals: np.ndarray, first: np.ndarray, candidates: np.ndarray, value: np.ndarray, key: np.ndarray
) -> None:
    """Where the intersection of each step's `first` key with another of `candidates` (not parallel to it) is
    less likely than `value` (steps,), that probability (with RECTANGLE_ROUNDING) and the other key (`key[:, 1]`),
    in place: the least likely pair, the earliest candidate among equals."""
    dots = np.abs(normals[events.row[first]] @ normals[events.row[candidates]].T)  # (steps, candidates)
    # a pair's value is at least RECTANGLE_ROUNDING, so only steps where `value` exceeds it can gain
    at, which = np.nonzero((dots < 1.0 - 1e-9) & (value > RECTANGLE_ROUNDING)[:, None])
    if not len(at):
        return
    both = events.joint(at, first[at], candidates[which], 0) + RECTANGLE_ROUNDING
    order = np.lexsort((which, both, at))
    lead = np.ones(len(order), dtype=bool)
    lead[1:] = at[order][1:] != at[order][:-1]
    pick = order[lead]
    step, best = at[pick], both[pick]
    better = best < value[step]
    value[step[better]] = best[better]
    key[step[better], 1] = candidates[which[pick][better]]


def _best_of_groups(groups: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Per slot whether it is the first of its group with the group's smallest value: (slots,) bool."""
    order = np.lexsort((np.arange(len(values)), values, groups))
    first = np.ones(len(order), dtype=bool)
    first[1:] = groups[order][1:] != groups[order][:-1]
    best = np.zeros(len(values), dtype=bool)
    best[order[first]] = True
    return best


def _padded(lists: list[list[int]]) -> np.ndarray:
    """Lists of keys as one array (len, longest), padded with -1."""
    out = np.full((len(lists), max((len(x) for x in lists), default=1)), -1, dtype=np.intp)
    for i, x in enumerate(lists):
        out[i, : len(x)] = x
    return out


def _interval(low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """P(low < Z <= high) for a standard normal Z, elementwise, from the nearer tail (no cancellation against 1)."""
    upper = low > 0.0
    return np.maximum(np.where(upper, ndtr(-low) - ndtr(-high), ndtr(high) - ndtr(low)), 0.0)


def _cheapest_trace(dfa: Dfa, available: np.ndarray, cost: np.ndarray, risk: np.ndarray) -> np.ndarray:
    """The relied-on atoms (steps, atoms) bool of an accepted symbol trace J_0 .. J_N, J_k within `available`
    (the plan's labels), that minimizes the summed `cost` of its atoms plus the risk before its last step
    (`risk` (steps,)); after that step it relies on nothing (the DFA must accept reading empty symbols).
    A shortest path over (step, DFA state): over at most MOST_CHOICES atoms every subset of each label is a
    candidate (`_subset_costs`, searched over the DFA's edges), over more those of `_candidates`."""
    steps, atoms = available.shape
    table = dfa.table
    accepts_after = np.zeros((steps, dfa.num_states), dtype=bool)
    ok = dfa.accepting_mask.copy()
    empty = table[:, 0]
    for k in range(steps - 1, -1, -1):
        accepts_after[k] = ok
        after = np.where(empty >= 0, ok[np.maximum(empty, 0)], False)
        if np.array_equal(after, ok):
            accepts_after[:k] = ok  # a fixed point of reading empty symbols holds at every earlier step
            break
        ok = after
    dist = np.full((steps + 1, dfa.num_states), np.inf)
    dist[0, dfa.initial] = 0.0
    every = atoms <= MOST_CHOICES
    if every:
        edges = _Edges.of(table, _subset_costs(available, cost))
        came = edges.forward(dist)
    else:
        masks, mask_cost = _candidates(available, cost)
        for k in range(steps):
            succ = table[:, masks[k]]
            total = dist[k][:, None] + mask_cost[k][None, :]
            valid = (succ >= 0) & np.isfinite(total)
            np.minimum.at(dist[k + 1], succ[valid], total[valid])
    ending = np.where(accepts_after, dist[1:], np.inf) + risk[:, None]
    if not np.isfinite(ending).any():
        return available.copy()
    last, end = np.unravel_index(int(np.argmin(ending)), ending.shape)
    q = int(end)
    symbols = np.zeros(steps, dtype=np.int64)
    if every:
        predecessors = came[: int(last) + 1].tolist()
        path = np.zeros(int(last) + 1, dtype=np.intp)
        for k in range(int(last), -1, -1):
            path[k] = predecessors[k][q]
            q = int(edges.source[path[k]])
        symbols[: len(path)] = edges.symbol(path)
    else:
        for k in range(int(last), -1, -1):
            total = dist[k][:, None] + mask_cost[k][None, :]
            flat_index = int(np.argmin(np.where(table[:, masks[k]] == q, total, np.inf)))
            q, s = divmod(flat_index, len(masks[k]))
            symbols[k] = masks[k][s]
    return (symbols[:, None] >> np.arange(atoms)[None, :]) & 1 == 1


EDGE_BLOCK = 1 << 20
"""Elements per block when the edges' cheapest symbols are found for many steps at once (bounds the memory)."""


@dataclass(frozen=True, eq=False)
class _Edges:
    """The DFA's edges q -> q' when every step offers every bitmask: `source` (E,) q, `incoming` (targets,
    most) the edges into each of `targets` (E pads, which reads inf) in order of source, `cost` (steps, E) the
    cheapest symbol's cost of each edge per step, `symbols` (E, most) each edge's weighed symbols (S pads) and
    `mask_cost` (steps, S + 1) the symbols' costs with an inf column for the pad."""

    source: np.ndarray
    targets: np.ndarray
    incoming: np.ndarray
    cost: np.ndarray
    symbols: np.ndarray
    mask_cost: np.ndarray

    @classmethod
    def of(cls, succ: np.ndarray, mask_cost: np.ndarray) -> _Edges:
        """The edges of the DFA table `succ` (states, bitmasks; -1 none) under `mask_cost` (steps, bitmasks), the
        costs of relying on each bitmask's atoms (additive and >= 0, inf outside the step's label). An edge's
        cost is its cheapest symbol's, found for all steps at once: rounding is monotone, so d + min c is the
        minimum of d + c over the edge's symbols, and the shortest path needs only the edges. A symbol with a
        one-atom-smaller symbol on the same edge never costs less than it, so only the others are weighed."""
        states, count = succ.shape
        q, s = np.nonzero(succ >= 0)
        atom = 1 << np.arange(max(count.bit_length() - 1, 0))
        smaller = s[:, None] & ~atom[None, :]
        covered = ((s[:, None] & atom[None, :]) > 0) & (succ[q[:, None], smaller] == succ[q, s][:, None])
        weighed = ~covered.any(axis=1)
        q, s = q[weighed], s[weighed]
        key = succ[q, s] * states + q  # by target, then source
        order = np.lexsort((s, key))
        q, s, key = q[order], s[order], key[order]
        edge_keys, first, sizes = np.unique(key, return_index=True, return_counts=True)
        cost = np.empty((len(mask_cost), len(edge_keys)))
        block = max(1, EDGE_BLOCK // max(len(s), 1))
        for a in range(0, len(mask_cost), block):
            cost[a : a + block] = np.minimum.reduceat(mask_cost[a : a + block][:, s], first, axis=1)
        targets, starts, counts = np.unique(edge_keys // states, return_index=True, return_counts=True)
        return cls(
            source=edge_keys % states,
            targets=targets,
            incoming=_grouped(starts, counts, len(edge_keys)),
            cost=cost,
            symbols=np.append(s, count)[_grouped(first, sizes, len(s))],
            mask_cost=np.concatenate([mask_cost, np.full((len(mask_cost), 1), np.inf)], axis=1),
        )

    def forward(self, dist: np.ndarray) -> np.ndarray:
        """Fill `dist` (steps + 1, states) from its first row, in place; returns each step's best incoming edge per
        state (steps, states), the first source among ties."""
        steps = len(dist) - 1
        came = np.zeros((steps, dist.shape[1]), dtype=np.intp)
        flat = np.full(len(self.source) + 1, np.inf)
        rows = np.arange(len(self.targets))
        for k in range(steps):
            np.add(dist[k][self.source], self.cost[k], out=flat[:-1])
            values = flat[self.incoming]
            best = values.argmin(axis=1)
            came[k, self.targets] = self.incoming[rows, best]
            dist[k + 1, self.targets] = values[rows, best]
        return came

    def symbol(self, path: np.ndarray) -> np.ndarray:
        """The cheapest symbol of edge path[k] at each step k (the first among equals)."""
        options = self.symbols[path]
        return options[np.arange(len(path)), self.mask_cost[np.arange(len(path))[:, None], options].argmin(axis=1)]


def _grouped(starts: np.ndarray, counts: np.ndarray, pad: int) -> np.ndarray:
    """Consecutive runs (starts, counts) of 0 .. n-1 as rows of indices (runs, longest), padded with `pad`."""
    out = np.full((len(starts), int(counts.max(initial=0))), pad, dtype=np.intp)
    run = np.repeat(np.arange(len(starts)), counts)
    out[run, np.arange(counts.sum()) - np.repeat(starts, counts)] = np.arange(counts.sum())
    return out


def _subset_costs(available: np.ndarray, cost: np.ndarray) -> np.ndarray:
    """The summed cost of relying on each bitmask's atoms at each step (steps, 2**atoms); inf for a bitmask with an
    atom outside the step's label."""
    atoms = available.shape[1]
    every = np.arange(1 << atoms)
    bits = ((every[:, None] >> np.arange(atoms)[None, :]) & 1).astype(bool)
    label = (available.astype(np.int64) << np.arange(atoms)).sum(axis=1)
    inside = (every[None, :] & ~label[:, None]) == 0
    return np.where(inside, np.where(available, cost, 0.0) @ bits.T, np.inf)


def _candidates(available: np.ndarray, cost: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Per step the bitmasks the trace may rely on over more than MOST_CHOICES atoms, and their summed costs: the
    atoms of negligible cost are always in, and so are the costly ones beyond the MOST_CHOICES costliest, whose
    subsets are weighed."""
    steps = len(available)
    cost = np.where(available, cost, 0.0)
    masks, costs = [], []
    for k in range(steps):
        index = np.flatnonzero(available[k])
        costly = index[cost[k, index] > NEGLIGIBLE]
        weighed = costly[np.argsort(-cost[k, costly], kind="stable")][:MOST_CHOICES]
        always = index[~np.isin(index, weighed)]
        base = int((1 << always.astype(np.int64)).sum())
        subsets = np.arange(1 << len(weighed))
        bits = (subsets[:, None] >> np.arange(len(weighed))[None, :]) & 1
        masks.append(base | (bits * (1 << weighed.astype(np.int64))[None, :]).sum(axis=1).astype(np.int64))
        costs.append(float(cost[k, always].sum()) + bits @ cost[k, weighed])
    return masks, costs


def mission_text(bound: MissionBound) -> str:
    """'mission >= 0.912 certified (Hunter; Boole 0.871), of which risk 0.004' for reports."""
    shown = math.floor(bound.probability * 1000) / 1000
    boole = math.floor(bound.boole_probability * 1000) / 1000
    risk = f", risk {bound.risk:.2g} included" if bound.risk > 0 else ""
    model = "" if bound.rule == "gated" else " in the paper rule's model"
    return f"mission >= {shown:.3f} certified{model} (Hunter; Boole {boole:.3f}{risk})"
