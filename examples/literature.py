"""The literature problems: nine standard optimal control problems with published optima.

The problems are the engine's literature suite (`benchmarks/literature_problems.py`: each
builder gives the OCP as a new user would write it, its published optimum and the source).
Each is solved from the engine's default guess, without tuning, at N = 50 by multiple
shooting (piecewise-constant controls, one RK4 step per interval) and by Legendre collocation
of degree 3 with polynomial controls, and compared with its published value.

    python examples/literature.py

`benchmarks/literature.py` runs the same suite at N = 50 ... 400 with every control option.
"""
from __future__ import annotations

import sys
from pathlib import Path

from fluid_ocp import ocp

# the suite's problem definitions live beside the benchmarks that use them
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from literature_problems import CASES  # noqa: E402

INTERVALS = 50
#: the two ways each problem is solved: name -> ocp.solve keywords
WAYS = {
    "shooting": dict(method="multiple-shooting"),
    "collocation": dict(method="collocation", degree=3, controls="polynomial"),
}


def main(intervals: int = INTERVALS) -> list[dict]:
    """Solve every problem both ways; print and return one row per problem and way."""
    rows = []
    print(f"{'problem':<20} {'way':<12} {'status':<10} {'J':>14} {'published J*':>14} {'|J - J*|':>9}")
    for build in CASES:
        case = build()
        for way, options in WAYS.items():
            sol = ocp.solve(case.problem, intervals=intervals, **options)
            error = abs(sol.objective - case.optimum)
            rows.append({"problem": case.name, "way": way, "status": sol.status,
                         "objective": sol.objective, "optimum": case.optimum, "error": error})
            print(f"{case.name:<20} {way:<12} {sol.status:<10} {sol.objective:>14.8f} "
                  f"{case.optimum:>14.8f} {error:>9.1e}")
    return rows


if __name__ == "__main__":
    main()
