"""System theory of the linear model (paper eq. (1)-(2)), in the style of python-control's statefbk: the
discrete LQR gain of the trajectory-following controller and the zero-order-hold discretization."""

from __future__ import annotations

import numpy as np
import scipy.linalg


def lqr_gain(A: np.ndarray, B: np.ndarray, Qw: np.ndarray, Rw: np.ndarray) -> np.ndarray:
    """Discrete LQR gain K = (R + B'PB)^-1 B'PA with P from scipy.linalg.solve_discrete_are."""
    P = scipy.linalg.solve_discrete_are(A, B, Qw, Rw)
    return np.linalg.solve(Rw + B.T @ P @ B, B.T @ P @ A)


def discretize(A: np.ndarray, B: np.ndarray, Q: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray,
                                                                               np.ndarray]:
    """Zero-order-hold A, B (scipy.signal.cont2discrete) and Van Loan's integral for the process noise Q."""
    # Imported here: scipy.signal takes 0.6 s to import and only continuous-time problems need it.
    from scipy.signal import cont2discrete

    n = A.shape[0]
    Ad, Bd, *_ = cont2discrete((A, B, np.eye(n), np.zeros((n, B.shape[1]))), dt, method="zoh")
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -A
    M[:n, n:] = Q
    M[n:, n:] = A.T
    F = scipy.linalg.expm(M * dt)
    Qd = F[n:, n:].T @ F[:n, n:]
    return Ad, Bd, 0.5 * (Qd + Qd.T)


def spectral_radius(M: np.ndarray) -> float:
    """The largest eigenvalue modulus of M; the closed loop A - BK is stable iff it is below 1."""
    return float(np.max(np.abs(np.linalg.eigvals(M))))
