"""`ocp bench`: the benchmark suite (to be filled in)."""
from __future__ import annotations


def add_parser(sub):
    p = sub.add_parser("bench", help="benchmark the project against plain-Opti baselines",
                       description="Run the benchmark suite, print a table and write bench.json.")
    p.add_argument("--quick", action="store_true", help="fewer cases and repeats")
    p.add_argument("--out", help="folder for bench.json (default results/bench)")
    return p


def run(args) -> int:
    raise NotImplementedError("ocp bench")
