"""What a compiled kernel would buy the drone's covariance recursion: eq. (6)-(8) for a batch of 32 beliefs over
20 steps with a given R per step, written as plain loops compiled by numba, against `covariance_recursion`.

numba is not a dependency of simba (docs/benchmarks.md says why); run this in a separate environment:

    python3 -m venv /tmp/nb && /tmp/nb/bin/pip install . numba
    OMP_NUM_THREADS=1 /tmp/nb/bin/python benchmarks/compiled_recursion.py

It prints the first call's time (compilation, or loading numba's cache), the largest relative difference between
the two recursions, and both rates in belief steps per second, interleaved over rounds.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from simba_cli.belief import belief_model, initial_belief, noise_at  # noqa: E402
from simba_cli.belief.propagation import covariance_recursion, nominal_rollout  # noqa: E402
from simba_cli.problem.loader import load_problem  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

try:
    import numba
except ImportError:
    sys.exit("this benchmark needs numba, which simba does not depend on: see the module docstring")


@numba.njit(cache=True)
def _product(X: np.ndarray, Y: np.ndarray, out: np.ndarray) -> None:
    """out = X Y for small dense matrices."""
    for i in range(X.shape[0]):
        for j in range(Y.shape[1]):
            acc = 0.0
            for k in range(X.shape[1]):
                acc += X[i, k] * Y[k, j]
            out[i, j] = acc


@numba.njit(cache=True)
def _recursion(A, C, Q, F, R, Sigma0, Lambda0):
    """Sigma, Lambda after each step for k beliefs (Sigma0, Lambda0 (k, n, n), R (k, steps, p, p))."""
    k, steps = R.shape[0], R.shape[1]
    n, p = A.shape[0], C.shape[0]
    Sigma_out = np.empty((k, steps, n, n))
    Lambda_out = np.empty((k, steps, n, n))
    T, P, FL = np.empty((n, n)), np.empty((n, n)), np.empty((n, n))
    CP, S, L, W = np.empty((p, n)), np.empty((p, p)), np.empty((p, p)), np.empty((p, n))
    At, Ct, Ft = A.T.copy(), C.T.copy(), F.T.copy()
    for r in range(k):
        Sigma, Lambda = Sigma0[r].copy(), Lambda0[r].copy()
        for t in range(steps):
            _product(A, Sigma, T)
            _product(T, At, P)
            P += Q  # Sigma^- = A Sigma A^T + Q
            _product(F, Lambda, T)
            _product(T, Ft, FL)  # F Lambda F^T
            _product(C, P, CP)
            _product(CP, Ct, S)
            S += R[r, t]  # innovation covariance C Sigma^- C^T + R
            for j in range(p):  # S = L L^T
                d = S[j, j]
                for m in range(j):
                    d -= L[j, m] * L[j, m]
                L[j, j] = np.sqrt(d)
                for i in range(j + 1, p):
                    e = S[i, j]
                    for m in range(j):
                        e -= L[i, m] * L[j, m]
                    L[i, j] = e / L[j, j]
            for c in range(n):  # W = L^-1 C Sigma^-, so L C Sigma^- = W^T W
                for i in range(p):
                    e = CP[i, c]
                    for m in range(i):
                        e -= L[i, m] * W[m, c]
                    W[i, c] = e / L[i, i]
            for i in range(n):
                for j in range(i + 1):
                    e = 0.0
                    for m in range(p):
                        e += W[m, i] * W[m, j]
                    Sigma[i, j] = Sigma[j, i] = P[i, j] - e
                    Lambda[i, j] = Lambda[j, i] = FL[i, j] + e
            Sigma_out[r, t] = Sigma
            Lambda_out[r, t] = Lambda
    return Sigma_out, Lambda_out


def main() -> None:
    problem = load_problem(ROOT / "problems" / "drone.yaml")
    model, b0 = belief_model(problem), initial_belief(problem)
    k, steps = 32, 20
    controls = np.random.default_rng(0).uniform(-1, 1, (k, steps, model.m))
    means = nominal_rollout(model, np.repeat(b0.mean[None], k, 0), controls)
    R = noise_at(model, means[..., model.position])
    Sigma0, Lambda0 = np.repeat(b0.Sigma[None], k, 0), np.repeat(b0.Lambda[None], k, 0)
    dyn = model.dynamics
    args = (dyn.A, dyn.C, dyn.Q, dyn.F, R, Sigma0, Lambda0)
    start = time.perf_counter()
    ours = _recursion(*args)
    print(f"first call (compile or load the cache): {time.perf_counter() - start:.2f} s")
    numpy_sigma, numpy_lambda, _ = covariance_recursion(model, Sigma0, Lambda0, R=R)
    diff = max(
        np.abs(ours[0] - numpy_sigma).max() / np.abs(numpy_sigma).max(),
        np.abs(ours[1] - numpy_lambda).max() / np.abs(numpy_lambda).max(),
    )
    print(f"largest relative difference to covariance_recursion: {diff:.1e}")
    runs = {
        "numba loops": lambda: _recursion(*args),
        "covariance_recursion (numpy)": lambda: covariance_recursion(model, Sigma0, Lambda0, R=R),
    }
    best = dict.fromkeys(runs, 0.0)
    for _ in range(5):
        for name, run in runs.items():
            calls, t0 = 0, time.process_time()
            while time.process_time() - t0 < 0.6:
                run()
                calls += 1
            best[name] = max(best[name], calls * k * steps / (time.process_time() - t0))
    for name, rate in best.items():
        print(f"{name}: {rate:,.0f} belief steps / CPU s (recursion only, drone, {k} controls x {steps} steps)")


if __name__ == "__main__":
    main()
