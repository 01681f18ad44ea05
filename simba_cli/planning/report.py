""" "No plan" explained: how far a failed run got, which task-plan transition it never made, which literal blocked
it with the best probability reached and where, and whether its beliefs ever got good measurements."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.special import ndtri

from simba_cli.belief import bounds, gated_choice, noise_index
from simba_cli.belief.noise import gated_candidates, noise_margins, noise_variances
from simba_cli.check.verify import shown_bound
from simba_cli.geometry import spread_limit, sufficient_spread
from simba_cli.planning.sampling import necessary_regions
from simba_cli.planning.space import SearchSpace


@dataclass(frozen=True)
class LiteralShortfall:
    """A literal a failed run needed: the best lower bound any belief reached for it, where, and its threshold."""

    atom: str
    best: float
    threshold: float
    where: tuple[float, ...]
    cuts: int = 0
    inradius: float | None = None
    spread_limit: float | None = None
    tightest: float | None = None
    spread_there: tuple[float, float] | None = None
    risk_there: float = 0.0
    spread_enough: float | None = None
    by_risk: int = 0
    risk_charged: float = 0.0

    @property
    def too_spread(self) -> bool:
        """Whether no belief the search reached could hold this inside literal: even the tightest one is wider,
        in its narrowest direction, than `spread_limit` (see `spread_limit`)."""
        return self.spread_limit is not None and self.tightest is not None and self.tightest > self.spread_limit

    @property
    def text(self) -> str:
        side = "outside" if self.atom.startswith("!") else "inside"
        what = f"{self.atom}: P({side} {self.atom.lstrip('!')})"
        if self.best <= 0.0:
            text = f"{what}: its lower bound never rose above 0 (threshold {self.threshold:g})"
        elif self.best >= self.threshold:
            text = (
                f"{what} reached {shown_bound(self.best)} (threshold {self.threshold:g}) at "
                "some belief, never together with the other literals the transition needs"
            )
        else:
            near = ", ".join(f"{x:.1f}" for x in self.where)
            text = f"{what} reached at most {shown_bound(self.best)} < {self.threshold:g}"
            text += f" near ({near})" if self.where else ""
            if self.spread_there is not None and not self.too_spread:
                narrow, wide = self.spread_there
                text += (
                    f", where the belief's position std was {narrow:.3g} in its narrowest direction and "
                    f"{wide:.3g} in its widest"
                )
                if self.spread_limit is not None and narrow > self.spread_limit:
                    text += f" (it needs at most {self.spread_limit:.3g} in some direction)"
                elif self.spread_limit is not None:
                    text += f" (the narrowest meets the necessary {self.spread_limit:.3g}; " + (
                        f"{self.spread_enough:.3g} in every direction would suffice at its centre)"
                        if self.spread_enough is not None
                        else "the region must also hold the spread along the other directions)"
                    )
            if self.risk_there > 0.0:
                text += f", after subtracting the risk {self.risk_there:.3g} charged by then"
        if self.by_risk:
            text += (
                f"; the risk ran out: {self.by_risk:,} of {self.cuts:,} cuts held {self.atom} before the gated rule's "
                f"risk charged so far was subtracted (up to {self.risk_charged:.3g})"
            )
        if self.too_spread:
            text += (
                f"; no belief the search reached can hold it: it needs a position std of at most "
                f"{self.spread_limit:.3g} in some direction ({self.atom}'s largest inscribed radius "
                f"{self.inradius:.3g} over {norm_quantile(self.threshold):.3g}, the threshold's normal "
                f"quantile), and the tightest belief had {self.tightest:.3g} in its narrowest direction"
            )
        return text

    def to_dict(self) -> dict:
        return {
            "atom": self.atom,
            "best": self.best,
            "threshold": self.threshold,
            "where": list(self.where),
            "spread_enough": self.spread_enough,
            "cuts": self.cuts,
            "inradius": self.inradius,
            "spread_limit": self.spread_limit,
            "tightest": self.tightest,
            "spread_there": list(self.spread_there) if self.spread_there else None,
            "risk_there": self.risk_there,
            "by_risk": self.by_risk,
            "risk_charged": self.risk_charged,
        }


def norm_quantile(p: float) -> float:
    """Phi^-1(p)."""
    return float(ndtri(p))


@dataclass(frozen=True)
class FailureReport:
    """How far a run without a plan got (see the module docstring)."""

    furthest_state: int | None
    distance: int | None
    transition: tuple[int, int] | None
    needed: tuple[LiteralShortfall, ...] = ()
    blocked: tuple[LiteralShortfall, ...] = ()
    localized: bool = False
    noise_regions: bool = True
    better_regions: bool = True
    assumed_worst: tuple[str, ...] = ()
    gate: float = 0.0
    tightest_spread: float | None = None
    start_spread: float | None = None
    vertices: int = 0
    best_vertex: int = 0
    notes: tuple[str, ...] = field(default=())

    @property
    def text(self) -> str:
        if self.furthest_state is None:
            return "no belief tree was grown"
        steps = "transition" if self.distance == 1 else "transitions"
        parts = [f"furthest DFA state {self.furthest_state} ({self.distance} {steps} from acceptance)"]
        if self.transition is not None:
            parts.append(f"never made the task plan's transition {self.transition[0]} -> {self.transition[1]}")
        needed = [f"needed {s.text}" for s in self.needed]
        blocked = [f"blocked by {s.text}" for s in self.blocked[:1]]
        # What the next transition needs leads when no belief reached it; else what cut the search.
        parts += needed + blocked if any(s.best < s.threshold for s in self.needed) else blocked + needed
        if self.tightest_spread is not None:
            if not self.noise_regions:
                where = "measurements are the same everywhere (the problem lists no noise regions)"
            elif not self.better_regions:
                where = "no listed noise region measures better than the default"
            elif self.localized:
                where = "the belief reached a good-measurement region"
            else:
                where = "the belief never reached a good-measurement region"
            parts.append(
                where + f" (position std, root mean square over the axes, down to "
                f"{self.tightest_spread:.3g}, start {self.start_spread:.3g})"
            )
        if self.assumed_worst:
            parts.append(
                f"near {', '.join(self.assumed_worst)} (an R not below the default's) the model "
                "assumed the worst R of the map, because the belief could be inside with more than the gate's "
                f"chance {self.gate:g}: a path about 3 standard deviations away keeps the default R"
            )
        return "; ".join(parts)

    def to_dict(self) -> dict:
        return {
            "furthest_state": self.furthest_state,
            "distance": self.distance,
            "transition": list(self.transition) if self.transition else None,
            "needed": [s.to_dict() for s in self.needed],
            "blocked": [s.to_dict() for s in self.blocked],
            "localized": self.localized,
            "noise_regions": self.noise_regions,
            "better_regions": self.better_regions,
            "assumed_worst": list(self.assumed_worst),
            "tightest_spread": self.tightest_spread,
            "start_spread": self.start_spread,
            "vertices": self.vertices,
            "text": self.text,
        }


def failure_report(space: SearchSpace, search, lead) -> FailureReport:
    """The report of a run that ended without an accepting vertex. Its best vertex, whose branch is the partial
    plan, is among the vertices of the DFA state nearest to acceptance the one with the best bound on a literal
    the next transition needs, or (no bound above 0) the one nearest to that literal's region."""
    tree = search.tree
    if not tree.size:
        return FailureReport(None, None, None)
    model, dfa = space.model, space.dfa
    q = int(tree.q[search.best])
    successor = lead.successor()
    nxt = int(successor[q]) if q < len(successor) else -1
    ids = tree.state_ids(q)
    means, covariances = tree.mean[ids], tree.Sigma[ids] + tree.Lambda[ids]
    risk = tree.risk[ids] if model.noise.rule == "gated" else None
    p_in, p_out = bounds(model, means, covariances, risk)
    index = {name: i for i, name in enumerate(model.propositions)}
    needed = []
    best_vertex, best_score = int(search.best), -np.inf
    tightest = None
    if nxt >= 0:
        for region in necessary_regions(dfa, space.problem, q, nxt):
            for name, prop in space.problem.propositions.items():
                if prop.region == region.name and name in index and any(a.name == name and a.inside for a in dfa.atoms):
                    i = index[name]
                    best = int(np.argmax(p_in[:, i]))
                    if tightest is None:
                        tightest = _tightest_std(space, tree)
                    r, limit = spread_limit(region, float(model.thresholds[i]))
                    needed.append(
                        LiteralShortfall(
                            name,
                            float(p_in[best, i]),
                            float(model.thresholds[i]),
                            tuple(float(x) for x in means[best, space.position]),
                            inradius=r,
                            spread_limit=limit,
                            tightest=tightest,
                            spread_enough=sufficient_spread(region, float(model.thresholds[i])),
                            spread_there=_std_range(space, covariances[best]),
                            risk_there=float(risk[best]) if risk is not None else 0.0,
                        )
                    )
                    if p_in[best, i] <= 0.0:
                        centre = np.mean([piece.vertices.mean(axis=0) for piece in region.pieces], axis=0)
                        best = int(np.argmin(np.linalg.norm(means[:, space.position] - centre, axis=1)))
                    score = float(p_in[best, i])
                    if score > best_score:
                        best_vertex, best_score = int(ids[best]), score
        for atom in (a for a in dfa.necessary_atoms(q, lambda r: r == nxt) if not a.inside):
            i = index[atom.name]
            best = int(np.argmax(p_out[:, i]))
            if p_out[best, i] >= model.thresholds[i]:
                continue  # held somewhere: not what stopped the transition
            needed.append(
                LiteralShortfall(
                    str(atom),
                    float(p_out[best, i]),
                    float(model.thresholds[i]),
                    tuple(float(x) for x in means[best, space.position]),
                )
            )
    blocked = sorted(search.blocked.values(), key=lambda b: -b.cuts)
    shortfalls = tuple(
        LiteralShortfall(
            str(b.atom),
            b.best,
            float(model.thresholds[index[b.atom.name]]),
            tuple(float(x) for x in b.where),
            b.cuts,
            by_risk=b.by_risk,
            risk_charged=b.risk,
        )
        for b in blocked
    )
    spread = tree.spread[: tree.size]
    fixes, worst = _noise_use(space, tree)
    return FailureReport(
        furthest_state=q,
        distance=space.distance.get(q),
        transition=(q, nxt) if nxt >= 0 else None,
        needed=tuple(needed),
        blocked=shortfalls,
        localized=fixes,
        noise_regions=bool(model.noise.entries),
        better_regions=any(space.problem.noise.better),
        assumed_worst=worst,
        gate=model.noise.gate,
        tightest_spread=float(spread.min()),
        start_spread=float(spread[0]),
        vertices=tree.size,
        best_vertex=best_vertex,
    )


def _stds(space: SearchSpace, covariances: np.ndarray) -> np.ndarray:
    """Position standard deviations of beliefs (..., n, n) along their principal directions, narrowest first
    (..., d): the square roots of the eigenvalues of each position covariance."""
    pos = np.asarray(space.position)
    return np.sqrt(np.maximum(np.linalg.eigvalsh(covariances[..., pos[:, None], pos]), 0.0))


def _std_range(space: SearchSpace, covariance: np.ndarray) -> tuple[float, float]:
    """One belief's position standard deviations in its narrowest and its widest direction."""
    w = _stds(space, covariance)
    return float(w[0]), float(w[-1])


def _tightest_std(space: SearchSpace, tree) -> float:
    """The smallest position standard deviation, in any direction, of any vertex's belief."""
    return float(_stds(space, tree.Sigma[: tree.size] + tree.Lambda[: tree.size])[..., 0].min())


def _noise_use(space: SearchSpace, tree) -> tuple[bool, tuple[str, ...]]:
    """Whether any vertex's belief is one the noise rule gives a better-measuring listed region's R (a fix), and the
    worse-measuring listed regions near which some vertex's belief got the map's worst R (the gated rule's last
    resort: no candidate was safe enough)."""
    model = space.model
    entries = model.noise.entries
    if not entries:
        return False, ()
    better = np.array(space.problem.noise.better, dtype=bool)
    means = tree.mean[: tree.size][:, model.position]
    if model.noise.rule != "gated":
        index = noise_index(model, means)
        return bool(better[index[index < entries]].any()), ()
    margins = noise_margins(model, means)
    rows = np.flatnonzero(gated_candidates(model, margins))
    if not len(rows):
        return False, ()
    covariances = tree.Sigma[rows] + tree.Lambda[rows]
    variances = noise_variances(model, covariances)
    choice = gated_choice(model, margins[rows], variances)[0]
    fixes = bool(better[choice[choice < entries]].any())
    if not (choice == entries + 1).any():
        return fixes, ()
    names = [name for (name, _), good in zip(space.problem.noise.entries, better, strict=True) if not good]
    return fixes, tuple(names)
