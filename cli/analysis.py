"""`ocp compare`, `ocp figures`, `ocp holdmap`: analytic controls beside optimal ones (stub)."""
from __future__ import annotations


def add_parsers(sub):
    p = sub.add_parser("compare", help="optimal vs the paper's analytic holding controls",
                       description="Solve the holding problem NAME and compute the paper's analytic scheme.")
    p.add_argument("problem", metavar="NAME|FILE.toml")
    p.add_argument("--out", help="folder (default results/NAME-compare)")
    return {"compare": run_compare}


def run_compare(args) -> int:
    raise NotImplementedError("ocp compare")
