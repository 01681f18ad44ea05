"""Assemble docs/benchmarks.md from the tables the benchmark scripts wrote under benchmarks/results/."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SECTIONS = [
    ("dfa.md", "benchmarks/dfa.py"),
    ("belief.md", "benchmarks/belief.py"),
    ("planner.md", "benchmarks/planner.py"),
    ("montecarlo.md", "benchmarks/montecarlo.py"),
]
HEAD = """# Benchmarks

Speed is measured here, not in timed tests. Each section is the table a script under `benchmarks/` printed,
with the command that made it; `python benchmarks/collect.py` rebuilds this page from
`benchmarks/results/`. The paper's Table I reproduction (`simba bench`) is in
[docs/results/](results/README.md). The machine: 2 cores (Intel Xeon, KVM guest), 24 GiB, shared with other
jobs while these ran, so absolute times are noisy; the ratios within one table are the point.
"""


def main() -> None:
    parts = [HEAD]
    for name, script in SECTIONS:
        text = (ROOT / "benchmarks" / "results" / name).read_text().strip()
        lines = text.splitlines()
        title = lines[0].lstrip("# ").strip() if lines[0].startswith("#") else name
        body = "\n".join(lines[1:] if lines[0].startswith("#") else lines).strip()
        parts.append(f"## {title}\n\n(`{script}`)\n\n{body}\n")
    (ROOT / "docs" / "benchmarks.md").write_text("\n".join(parts))


if __name__ == "__main__":
    main()
