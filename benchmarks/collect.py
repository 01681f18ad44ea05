"""Assemble docs/benchmarks.md from the tables the benchmark scripts wrote under benchmarks/results/."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SECTIONS = [
    ("dfa.md", "benchmarks/dfa.py", ""),
    (
        "belief.md",
        "benchmarks/belief.py",
        """\
Against the goal of 20x filterpy per CPU second under the default (gated) rule: underwater reaches
21.1x with 32 controls and 32.6x with 256; the drone 9.1x and 10.0x, **short of the goal**. The ratios are
medians over five interleaved rounds; on this shared VM the filterpy row alone has read from 16,600 to
24,400 steps/s on different runs, so the underwater 32-batch reads 19x to 21x from run to run.

Where the drone's time goes (pyinstrument, 32 controls): 58 % in the covariance recursion and 36 % in the
labels. The recursion's cost is a batched Cholesky of the 12 x 12 joint array per belief (p + n = 12), plus the
gated rule's choice at the 14 of 20 steps where some nominal is in the GPS layer. The labels' cost is `ndtr`
for every half-space of a nearby piece, plus the pairwise outside bound, which changes a label for 229 of
the 252 beliefs it is evaluated for.

Orthogonal faces under the drone's axis-aligned covariance are uncorrelated, so a pair's joint violation is
v_i v_j, with no Owen's T; that cut the labels from 1.42 to 0.96 ms per 32 x 20 batch. What is left is
numpy's cost per call: at 32 beliefs a step is about ten array operations of a few microseconds each,
whatever their size. The filterpy loop it is measured against updates one 6 x 6 covariance and computes no
labels.

What compiled code would buy (`benchmarks/compiled_recursion.py`, in a separate environment with numba
0.68.1, which simba does not depend on): the drone's recursion alone, with R given per step, as plain loops
compiled by numba runs 0.76-1.08 million belief steps per CPU second against 0.47-0.57 million for
`covariance_recursion`, 1.6-1.9x, and agrees with it to 4e-16. Its first call compiles for 5.5 s, and every
later process loads numba's cache in about 0.3 s. The whole batch's step is 4.5-6.5 us per belief, of
which the plain recursion is 1.7 us: the rest is the gated rule's choice, the labels and the rollout, so
reaching 20x on the drone would take compiling the whole step, not only the recursion, and every plan's
low bits would change with it (so would every committed table).""",
    ),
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
