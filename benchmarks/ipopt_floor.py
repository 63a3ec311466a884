"""Where an IPOPT iteration's time goes: function evaluations against IPOPT itself.

Run: python benchmarks/ipopt_floor.py [--repeats 3]

For transfer-circle (multiple shooting, compiled structured derivatives) at N = 50, 100, 200
and 1 or 4 RK4 sub-steps per interval, prints medians over the repeats of: IPOPT iterations,
ms per iteration in all, of which evaluations (``t_wall_nlp_*``) and IPOPT's own work (the
rest: KKT factorizations and solves in MUMPS, line search, bookkeeping), and the share of
iterations with an inertia correction (IPOPT regularized the Hessian, which costs at least one
more factorization). IPOPT's own part does not depend on the sub-steps: it is the floor of
an iteration with this linear solver, whatever the evaluations cost. A last row solves
hold-circle (fixed horizon, almost no inertia corrections) on the same N = 100 grid.
"""
from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import suite  # noqa: E402

from fluid_ocp import ocp  # noqa: E402
from fluid_ocp.problems import load_problem  # noqa: E402
from fluid_ocp.problems.build import build  # noqa: E402


def measure(problem, guess, intervals, substeps, repeats, ipopt):
    tr = ocp.make_transcription(problem, intervals, ocp.Discretization(substeps=substeps, compile=True))
    rows = []
    for _ in range(repeats):
        sol = tr.solve(guess, solver=ocp.SolverOptions(ipopt=ipopt, verify=False))
        st, it = sol.stats, max(sol.stats["iterations"], 1)
        rows.append({"iterations": st["iterations"], "objective": sol.objective,
                     "total": 1e3 * st["t_solve"] / it, "eval": 1e3 * st["t_eval"] / it,
                     "ipopt": 1e3 * (st["t_solve"] - st["t_eval"]) / it,
                     "corrected": st["inertia_corrections"] / it, "compiled": tr.compiled})
    return {k: (statistics.median(r[k] for r in rows) if isinstance(rows[0][k], float) else rows[0][k])
            for k in rows[0]}


def _row(label, r):
    print(f"{label}{r['iterations']:>6}{r['objective']:>13.8f}{r['total']:>9.2f}"
          f"{r['eval']:>8.2f}{r['ipopt']:>8.2f}{100 * r['corrected']:>14.0f}%"
          + ("" if r["compiled"] else "  (not compiled)"))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    spec = load_problem("transfer-circle")
    built = build(spec)
    ipopt = {"max_iter": spec.solver["max_iter"]}
    print(f"transfer-circle, multiple shooting, compiled kernels, median of {args.repeats}; "
          f"machine: {suite.machine()['cpu']}, {suite.machine()['nproc']} cores")
    print(f"{'N':>5}{'substeps':>9}{'iter':>6}{'objective':>13}{'ms/iter':>9}{'eval':>8}"
          f"{'IPOPT':>8}{'inertia corr.':>15}")
    for n in (50, 100, 200):
        for m in (1, 4):
            _row(f"{n:>5}{m:>9}", measure(built.problem, built.guess, n, m, args.repeats, ipopt))
    hold = build(load_problem("hold-circle"))
    print("hold-circle (fixed horizon), multiple shooting:")
    _row(f"{100:>5}{4:>9}", measure(hold.problem, hold.guess, 100, 4, args.repeats, ipopt))


if __name__ == "__main__":
    main()
