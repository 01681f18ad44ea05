"""The steering law of a belief-tree extension (docs/architecture.md): a saturated tracking law on the nominal model.

A random constant control held for many steps mostly flies off on a double integrator. Instead the nominal
control of each step tracks a reference that moves toward the sample: the reference state has the sample's
position, clipped to `lookahead` from the current nominal position, and zero in the other coordinates, and
u = clip(K (x_ref - x)) with the problem's own feedback gain K (the authors' unicycle code does the same in
effect: its control is a reference tracked by a PD law). The per-step controls are what a plan stores.
"""

from __future__ import annotations

import numpy as np


def steer(
    A: np.ndarray,
    B: np.ndarray,
    K: np.ndarray,
    position: np.ndarray,
    x0: np.ndarray,
    targets: np.ndarray,
    steps: int,
    lookahead: float,
    control_bounds: np.ndarray,
    state_bounds: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Steer k nominal states x0 (k, n) toward `targets` (k, d) for `steps` steps, all rows at once.

    Returns the per-step controls (k, steps, m) and, per row, the number of leading steps whose nominal
    state stays inside `state_bounds` (n x 2); controls past that length are not meaningful."""
    k, n = x0.shape
    low, high = control_bounds[:, 0], control_bounds[:, 1]
    s_low, s_high = state_bounds[:, 0], state_bounds[:, 1]
    At, Bt, Kt = A.T, B.T, K.T
    controls = np.empty((k, steps, B.shape[1]))
    lengths = np.full(k, steps, dtype=np.intp)
    alive = np.ones(k, dtype=bool)
    x = np.array(x0, dtype=float)
    ref = np.zeros((k, n))
    for t in range(steps):
        offset = targets - x[:, position]
        norm = np.sqrt(np.einsum("ij,ij->i", offset, offset))
        scale = np.minimum(1.0, lookahead / np.maximum(norm, 1e-12))
        ref[:, position] = x[:, position] + offset * scale[:, None]
        u = np.clip((ref - x) @ Kt, low, high)
        controls[:, t] = u
        x = x @ At + u @ Bt
        out = alive & (np.any(x < s_low, axis=1) | np.any(x > s_high, axis=1))
        lengths[out] = t
        alive &= ~out
    return controls, lengths
