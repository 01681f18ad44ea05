"""System theory of the linear model (paper eq. (1)-(2)), in the style of python-control's statefbk: the
discrete LQR gain of the trajectory-following controller, the zero-order-hold discretization, and the floor
below which no filter covariance can fall."""

from __future__ import annotations

import numpy as np
import scipy.linalg


def lqr_gain(A: np.ndarray, B: np.ndarray, Qw: np.ndarray, Rw: np.ndarray) -> np.ndarray:
    """Discrete LQR gain K = (R + B'PB)^-1 B'PA with P from scipy.linalg.solve_discrete_are."""
    P = scipy.linalg.solve_discrete_are(A, B, Qw, Rw)
    return np.linalg.solve(Rw + B.T @ P @ B, B.T @ P @ A)


def discretize(A: np.ndarray, B: np.ndarray, Q: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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


def loewner_leq(R: np.ndarray, S: np.ndarray) -> bool:
    """R <= S in the Loewner order (S - R positive semi-definite), to a tolerance relative to their scale."""
    scale = max(float(np.max(np.abs(R))), float(np.max(np.abs(S))), 1e-300)
    return bool(np.linalg.eigvalsh(S - R)[0] >= -1e-12 * scale)


def spectral_radius(M: np.ndarray) -> float:
    """The largest eigenvalue modulus of M; the closed loop A - BK is stable iff it is below 1."""
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def noise_floor(Rs: list[np.ndarray]) -> np.ndarray:
    """A common Loewner lower bound of measurement covariances: the elementwise minimum of the diagonals when
    every R is diagonal, else the smallest eigenvalue of any of them times the identity."""
    Rs = [np.asarray(R, dtype=float) for R in Rs]
    if all(np.count_nonzero(R - np.diag(np.diag(R))) == 0 for R in Rs):
        return np.diag(np.min([np.diag(R) for R in Rs], axis=0))
    return min(float(np.linalg.eigvalsh(R)[0]) for R in Rs) * np.eye(len(Rs[0]))


def covariance_floor(
    A: np.ndarray,
    Q: np.ndarray,
    C: np.ndarray,
    R_floor: np.ndarray,
    Sigma0: np.ndarray,
    limit: int = 10_000,
    tol: float = 1e-12,
):
    """Loewner lower bounds on the state's covariance Sigma_t + Lambda_t around the nominal after each step
    t >= 1 (eq. (6)-(8)), yielded until they converge. Sigma^+ + Lambda^+ = Sigma^- + F Lambda F^T >= Sigma^- =
    A Sigma_{t-1} A^T + Q; the update Sigma^+ = Sigma^- - Sigma^- C^T (C Sigma^- C^T + R)^-1 C Sigma^- grows
    with Sigma^- and with R, so by induction Sigma_t >= Y_t, the filter's own recursion from Sigma0 with R_floor
    at every step, for any R_t >= R_floor; the bound yielded for step t is A Y_{t-1} A^T + Q. If the Y_t have
    not converged (relative change below tol) within `limit` steps, Q, a bound at every step, ends the list."""
    Y = np.asarray(Sigma0, dtype=float)
    for _ in range(limit):
        prior = A @ Y @ A.T + Q
        yield 0.5 * (prior + prior.T)
        post = prior - prior @ C.T @ np.linalg.solve(C @ prior @ C.T + R_floor, C @ prior)
        post = 0.5 * (post + post.T)
        if np.max(np.abs(post - Y)) <= tol * (1.0 + np.max(np.abs(post))):
            return
        Y = post
    yield np.asarray(Q, dtype=float)
