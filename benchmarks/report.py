"""The markdown page a benchmark script writes: a title, the command that made it, the machine and a caption,
then its table; and writing it where `--write` says."""

from __future__ import annotations

import os
import platform
import sys
from pathlib import Path

import numpy as np


def machine(numpy: bool = False) -> str:
    """'Machine: CPU, N cores, Python V' (and the numpy version), the caption's first sentence."""
    cpu = platform.processor() or platform.machine()
    text = f"Machine: {cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"
    return text + (f", numpy {np.__version__}." if numpy else ".")


def page(title: str, script: str, caption: str, lines: list[str]) -> str:
    """The page: `# title`, the command line that ran `script` (this process's arguments), `caption`, `lines`."""
    command = f"python benchmarks/{script} " + " ".join(sys.argv[1:])
    return "\n".join([f"# {title}", "", "```", command, "```", "", caption, "", *lines, ""])


def write(path: Path | None, text: str) -> None:
    """Write `text` to `path` (its folder made), if a path was given."""
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
