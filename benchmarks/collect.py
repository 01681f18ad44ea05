"""Assemble docs/benchmarks.md from the tables the benchmark scripts wrote under benchmarks/results/."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SECTIONS = [
    ("dfa.md", "benchmarks/dfa.py", ""),
    ("belief.md", "benchmarks/belief.py", """\
Against the goal of 20x filterpy per CPU second under the default (gated) rule: underwater reaches
18.9x with 32 controls and 25.8x with 256; the drone 8.1x and 9.2x, **short of the goal**. Where the drone's
time goes (pyinstrument, 256 controls): 56 % in the labels, 37 % of the total in the pairwise outside bound
of its 3D boxes (a bivariate normal CDF through Owen's T per pair that can change a label), and 40 % in the
covariance recursion, whose batched Cholesky factors a 12 x 12 joint array per belief (p + n = 12). The
filterpy loop it is measured against updates a 6 x 6 covariance and computes no labels. The drone's 256-batch
is now faster per step than its 32-batch (209,000 against 184,000 steps/s; the code before the gated rule had it
the other way round, 146,000 against 205,000)."""),
    ("montecarlo.md", "benchmarks/montecarlo.py", ""),
]
HEAD = """# Benchmarks

Speed is measured here, not in timed tests. Each section is the table a script under `benchmarks/` printed,
with the command that made it; `python benchmarks/collect.py` rebuilds this page from
`benchmarks/results/`. Planning time (the paper's Table I protocol and the problem suite, 20 trials
each, with `simba bench`) is in [docs/results/](results/README.md). The machine: 2 cores (Intel Xeon, KVM
guest), 24 GiB, shared with other jobs while these ran, so absolute times are noisy; the ratios within one
table are the point.
"""


def main() -> None:
    parts = [HEAD]
    for name, script, note in SECTIONS:
        text = (ROOT / "benchmarks" / "results" / name).read_text().strip()
        lines = text.splitlines()
        title = lines[0].lstrip("# ").strip() if lines[0].startswith("#") else name
        body = "\n".join(lines[1:] if lines[0].startswith("#") else lines).strip()
        parts.append(f"## {title}\n\n(`{script}`)\n\n{body}\n" + (f"\n{note}\n" if note else ""))
    (ROOT / "docs" / "benchmarks.md").write_text("\n".join(parts))


if __name__ == "__main__":
    main()
