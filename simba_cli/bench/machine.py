"""What a bench's timings and trees were computed on: the CPU, and the numerical build (numpy, its BLAS and the
SIMD paths numpy dispatches to), because a search tree is sensitive to the last bit of a float and those decide
the last bits (docs/bench.md, "Reproducibility")."""

from __future__ import annotations

import ctypes
import os
import platform
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import scipy

from simba_cli import __version__
from simba_cli.bench.config import default_jobs

# The environment variables that change which kernels numpy and OpenBLAS run.
KERNEL_VARIABLES = ("NPY_DISABLE_CPU_FEATURES", "NPY_ENABLE_CPU_FEATURES", "OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def blas_kernel(library: str | None) -> str | None:
    """The kernel OpenBLAS chose at run time (its `get_corename`), or None where it cannot be asked: numpy's
    build configuration names only the kernels compiled in, not the one this CPU runs."""
    if not library:
        return None
    for path in sorted(Path(np.__file__).parent.parent.glob("numpy*libs/*openblas*")):
        try:
            lib = ctypes.CDLL(str(path))
        except OSError:
            continue
        for symbol in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename", "openblas_get_corename"):
            function = getattr(lib, symbol, None)
            if function is not None:
                function.restype = ctypes.c_char_p
                name = function()
                return name.decode() if name else None
    return None


def numerics_info() -> dict:
    """numpy's and scipy's versions, numpy's BLAS build and run-time kernel, its SIMD baseline and dispatched
    extensions, and the kernel-selecting environment variables that are set."""
    config: Mapping[str, Any]
    try:
        config = np.show_config(mode="dicts")
    except TypeError:  # numpy < 1.25 only prints its configuration
        config = {}
    blas = config.get("Build Dependencies", {}).get("blas", {})
    simd = config.get("SIMD Extensions", {})
    return {
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "blas": " ".join(str(blas[k]) for k in ("name", "version") if blas.get(k)) or "unknown",
        "blas_kernel": blas_kernel(blas.get("name")),
        "simd_baseline": list(simd.get("baseline", [])),
        "simd_found": list(simd.get("found", [])),
        "environment": {k: os.environ[k] for k in KERNEL_VARIABLES if k in os.environ},
    }


def machine_info() -> dict:
    """The CPU, cores, system, Python, simba and the numerical build the timings were measured on."""
    return {
        "nproc": default_jobs(),
        "cpu": _cpu(),
        "system": f"{platform.system()} {platform.release()}",
        "python": platform.python_version(),
        "simba": __version__,
        "numerics": numerics_info(),
    }


def numerics_line(machine: dict) -> str:
    """One line for a table caption, e.g. 'numpy 2.4.6 (SIMD X86_V2 + X86_V3 X86_V4), scipy-openblas 0.3.31
    (kernel Haswell)'; empty for a summary written before the numerics were recorded."""
    numerics = machine.get("numerics")
    if not numerics:
        return ""
    simd = " ".join(numerics["simd_baseline"]) + (
        " + " + " ".join(numerics["simd_found"]) if numerics["simd_found"] else ""
    )
    kernel = f" (kernel {numerics['blas_kernel']})" if numerics.get("blas_kernel") else ""
    settings = "".join(f", {k}={v}" for k, v in numerics["environment"].items())
    return f"numpy {numerics['numpy']} (SIMD {simd}), scipy {numerics['scipy']}, {numerics['blas']}{kernel}{settings}"


__all__ = ["KERNEL_VARIABLES", "blas_kernel", "machine_info", "numerics_info", "numerics_line"]
