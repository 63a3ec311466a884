"""Benchmark: NLP construction time versus the number of intervals N.

Run ``python benchmarks/build_time.py`` to time building (transcription plus IPOPT
solver creation) at N = 50..1000 and fit the exponent of ``t ~ N**a``. (Moved out of the
engine package ``ocp/``: it is a benchmark, not part of the engine.)
"""

from __future__ import annotations

import argparse
import time
from typing import Dict, Optional, Sequence

import casadi as ca
import numpy as np

from fluid_ocp.ocp import OCP
from fluid_ocp.ocp.solvers.ipopt import nlpsol
from fluid_ocp.ocp.transcriptions.registry import Discretization, make_transcription

__all__ = ["benchmark_problem", "build_seconds", "fit_exponent", "benchmark", "main"]


def benchmark_problem() -> OCP:
    """A small nonlinear problem (Van der Pol with a path constraint and a free tf)."""
    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u"), ca.SX.sym("p", 1)
    f = ca.Function("f", [x, u, p], [ca.vertcat(x[1], p[0] * (1 - x[0] ** 2) * x[1] - x[0] + u)])
    lagrange = ca.Function("L", [x, u, p], [x[0] ** 2 + x[1] ** 2 + u**2])
    path = ca.Function("g", [x, u, p], [x[0] + u])
    x0, xf, tf = ca.SX.sym("x0", 2), ca.SX.sym("xf", 2), ca.SX.sym("tf")
    mayer = ca.Function("m", [x0, xf, tf, p], [tf])
    return OCP(f, (1.0, 10.0), u_lb=-1, u_ub=1, x0_lb=[0, 1], x0_ub=[0, 1], xf_lb=[0, 0],
               xf_ub=[0, 0], path=path, g_ub=2.0, mayer=mayer, lagrange=lagrange, p=[1.0])


def build_seconds(problem: OCP, method: str, intervals: int, repeat: int = 2, **options) -> float:
    """Best-of-`repeat` time to build the transcription and its IPOPT solver."""
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        tr = make_transcription(problem, intervals, Discretization(method=method, **options))
        nlpsol(tr, {"print_level": 0, "sb": "yes"})
        best = min(best, time.perf_counter() - start)
    return float(best)


def fit_exponent(intervals: Sequence[int], seconds: Sequence[float]) -> float:
    """Least-squares slope of log(seconds) against log(intervals)."""
    return float(np.polyfit(np.log(intervals), np.log(seconds), 1)[0])


def benchmark(problem: Optional[OCP] = None, method: str = "multiple-shooting",
              intervals: Sequence[int] = (50, 100, 200, 500, 1000), repeat: int = 2,
              **options) -> Dict[str, object]:
    """Time builds over `intervals` and fit the growth exponent.

    Returns
    -------
    dict
        ``intervals``, ``seconds`` and ``exponent``.
    """
    problem = benchmark_problem() if problem is None else problem
    seconds = [build_seconds(problem, method, n, repeat, **options) for n in intervals]
    return {"intervals": list(intervals), "seconds": seconds,
            "exponent": fit_exponent(intervals, seconds)}


def main(argv=None) -> None:
    """Command line: print build times and the fitted exponent per method."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--intervals", type=int, nargs="+", default=[50, 100, 200, 500, 1000])
    parser.add_argument("--methods", nargs="+", default=["multiple-shooting", "collocation"])
    args = parser.parse_args(argv)
    for method in args.methods:
        result = benchmark(method=method, intervals=args.intervals)
        rows = ", ".join(f"N={n}: {s * 1e3:.1f} ms" for n, s in zip(result["intervals"], result["seconds"]))
        print(f"{method}: {rows}; exponent {result['exponent']:.2f}")


if __name__ == "__main__":
    main()
