"""The literature suite: standard OCPs with published optima, from the engine's default guess.

    python benchmarks/literature.py [--intervals 50,100,200,400] [--only steering,...]
                                    [--controls constant|polynomial|continuous] [--retries 3]
                                    [--scaling] [--full]

Every problem of :mod:`literature_problems` is solved as a new user would (``ocp.solve`` with
no guess) by multiple shooting and by Legendre collocation of degree 3, at each N. Prints one
markdown row per problem and transcription: the statuses, |J - J*| at each N, the iterations
and the CPU seconds of all solves (``--full``: one row per solve, with the attempts of the
retry policy). The problems, their sources and published values are in literature_problems.py.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fluid_ocp import ocp  # noqa: E402
from literature_problems import CASES  # noqa: E402

METHODS = ("multiple-shooting", "collocation")


def run(case, method, n, controls, retries, scaling=False):
    """Solve one case; returns a dict row."""
    extra = {"controls": controls} if method == "collocation" and controls != "constant" else {}
    start = time.process_time()
    sol = ocp.solve(case.problem, method=method, intervals=n, degree=3, retry=ocp.Retry(count=retries),
                    verify=False, scaling=scaling, **extra)
    return {"case": case.name, "method": method, "N": n, "status": sol.status,
            "objective": sol.objective, "error": abs(sol.objective - case.optimum),
            "iterations": sol.stats["iterations"], "attempts": len(sol.attempts),
            "cpu": time.process_time() - start, "message": sol.message}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--intervals", default="50,100,200,400")
    parser.add_argument("--only", default="")
    parser.add_argument("--controls", default="constant",
                        help="collocation controls: constant, polynomial or continuous")
    parser.add_argument("--retries", type=int, default=3)
    parser.add_argument("--scaling", action="store_true", help="automatic scaling (ocp.derivatives.scaling)")
    parser.add_argument("--full", action="store_true", help="one row per solve")
    args = parser.parse_args(argv)
    grid = [int(v) for v in args.intervals.split(",")]
    only = set(filter(None, args.only.split(",")))
    cases = [build() for build in CASES]
    cases = [c for c in cases if not only or c.name in only]

    print(f"collocation: Legendre degree 3, controls {args.controls}; shooting: RK4, 1 step per "
          f"interval; default guess; retries {args.retries}; scaling {args.scaling}\n")
    if args.full:
        print("| problem | method | N | status | objective | published | abs. error | iterations | attempts | CPU s |")
        print("|---|---|---:|---|---:|---:|---:|---:|---:|---:|")
    else:
        heads = " | ".join(f"error N={n}" for n in grid)
        print(f"| problem | kind | published J* | method | statuses | {heads} | iterations | attempts | CPU s |")
        print("|---|---|---:|---|---|" + "---:|" * len(grid) + "---:|---:|---:|")
    worst, failures, iterations = 0.0, 0, 0
    for case in cases:
        for method in METHODS:
            rows = [run(case, method, n, args.controls, args.retries, args.scaling) for n in grid]
            iterations += sum(r["iterations"] for r in rows)
            failures += sum(r["status"] != "solved" for r in rows)
            worst = max([worst] + [r["error"] for r in rows])
            if args.full:
                for r in rows:
                    print(f"| {case.name} | {method} | {r['N']} | {r['status']} | {r['objective']:.9g} | "
                          f"{case.optimum:.9g} | {r['error']:.1e} | {r['iterations']} | {r['attempts']} | "
                          f"{r['cpu']:.2f} |")
                continue
            statuses = sorted({r["status"] for r in rows})
            errors = " | ".join(f"{r['error']:.1e}" for r in rows)
            its = "/".join(str(r["iterations"]) for r in rows)
            att = "/".join(str(r["attempts"]) for r in rows)
            cpu = sum(r["cpu"] for r in rows)
            print(f"| {case.name} | {case.kind} | {case.optimum:.8g} | {method} | {', '.join(statuses)} | "
                  f"{errors} | {its} | {att} | {cpu:.2f} |")
    print(f"\nnot solved: {failures}; largest |J - J*|: {worst:.1e}; iterations in all: {iterations}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
