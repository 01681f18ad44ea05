"""Print the environment that makes numpy and OpenBLAS run other kernels than this CPU's best, as shell exports,
for a second run of the test suite (`make test-portable` evaluates them; .ci/run calls it): a test whose floats
only match on one CPU then fails at home, not on a user's machine. numpy's dispatched SIMD targets that this CPU
has are disabled (NPY_DISABLE_CPU_FEATURES), and OpenBLAS is told to use an older core (OPENBLAS_CORETYPE)
unless the machine already sets one, which is kept: some machines set it because their OpenBLAS needs it."""

from __future__ import annotations

import os
import platform
import shlex

OLDER_CORE = {"x86_64": "Sandybridge", "amd64": "Sandybridge", "aarch64": "ARMV8", "arm64": "ARMV8"}


def _multiarray():
    try:
        from numpy._core import _multiarray_umath
    except ImportError:  # numpy < 2
        from numpy.core import _multiarray_umath
    return _multiarray_umath


def reduced_environment() -> dict[str, str]:
    """The variables to set: the SIMD targets to disable (those numpy dispatches to and this CPU has), and the
    OpenBLAS core."""
    umath = _multiarray()
    found = [f for f in umath.__cpu_dispatch__ if umath.__cpu_features__.get(f)]
    env = {"NPY_DISABLE_CPU_FEATURES": " ".join(found)} if found else {}
    core = OLDER_CORE.get(platform.machine().lower())
    if core and "OPENBLAS_CORETYPE" not in os.environ:
        env["OPENBLAS_CORETYPE"] = core
    return env


if __name__ == "__main__":
    print("\n".join(f"export {k}={shlex.quote(v)}" for k, v in reduced_environment().items()))
