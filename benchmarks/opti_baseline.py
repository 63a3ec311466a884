"""The baseline: the same optimal control problem written the usual way, with CasADi Opti.

A Python loop over the intervals builds one MX expression per RK4 stage (multiple
shooting) or per collocation point, as CasADi's examples and most papers do. No mapping,
no expansion, no code generation, default Opti/IPOPT settings plus the options passed in.

It reads the problem data (dynamics, bounds, p, objective) from an :class:`ocp.OCP`, so both
sides solve the same problem, and samples the initial guess from the same :class:`ocp.Guess`
at the same points as the project (nodes, interval midpoints, collocation points).

Run: python benchmarks/opti_baseline.py [--problem transfer-circle] [--method multiple-shooting]
     [--intervals 100] [--substeps 1] [--repeats 3] [--body A B]

solves the named problem (its problem file's guess) with Opti, the engine with IPOPT and the
engine with fatrop (compiled kernels), interleaved, and prints the medians of process CPU time
(the machine may be shared): per solve (build + solve) and per iteration (the NLP solver's
``t_proc_total`` over its iterations; for the engine split into evaluations, ``t_proc_nlp_*``,
and the solver's own work), and Opti's over each side's (per iteration and per solve).
"""
from __future__ import annotations

import time

import casadi as ca
import numpy as np

from fluid_ocp.ocp.transcriptions.collocation import collocation_scheme
from fluid_ocp.ocp.guess import linear_guess
from fluid_ocp.ocp.solvers.ipopt import LINEAR_SOLVER  # the engine's MUMPS setting, for equal options

DETECT_SIMPLE_BOUNDS = True


def _bound(opti, expr, lo, hi):
    """lo <= expr <= hi row by row, skipping infinite sides (fixed when lo == hi)."""
    for i in range(expr.shape[0]):
        if lo[i] == hi[i]:
            opti.subject_to(expr[i, :] == lo[i])
        elif np.isfinite(lo[i]) and np.isfinite(hi[i]):
            opti.subject_to(opti.bounded(lo[i], expr[i, :], hi[i]))
        elif np.isfinite(lo[i]):
            opti.subject_to(expr[i, :] >= lo[i])
        elif np.isfinite(hi[i]):
            opti.subject_to(expr[i, :] <= hi[i])


def solve_opti(problem, method="multiple-shooting", intervals=50, guess=None, substeps=4,
               degree=3, scheme="legendre", ipopt=None) -> dict:
    """Build and solve `problem` with Opti; never raises for a failed solve.

    Returns
    -------
    dict
        ``objective``, ``iterations``, ``status``, ``success``, ``build_seconds`` (everything
        but IPOPT's own wall time), ``solve_seconds`` (IPOPT ``t_wall_total``), ``wall_seconds``.
    """
    pr, N = problem, int(intervals)
    start, cpu_start = time.perf_counter(), time.process_time()
    guess = linear_guess(pr) if guess is None else guess
    f, L, path = pr.dynamics, pr.lagrange, pr.path
    opti = ca.Opti()
    X = opti.variable(pr.nx, N + 1)
    U = opti.variable(pr.nu, N)
    p = opti.parameter(pr.n_p)
    opti.set_value(p, pr.p)
    if pr.free_time:
        T = opti.variable()
        opti.subject_to(opti.bounded(pr.tf_bounds[0], T, pr.tf_bounds[1]))
    else:
        T = pr.tf
    h = T / N
    tf0 = float(np.clip(guess.tf, *pr.tf_bounds)) if pr.free_time else pr.tf
    nodes = np.linspace(0.0, tf0, N + 1)
    cost = 0
    if method == "multiple-shooting":
        dt = h / substeps
        for k in range(N):
            x, uk = X[:, k], U[:, k]
            for _ in range(substeps):       # RK4 with the Lagrange integrand as an extra state
                k1, q1 = f(x, uk, p), L(x, uk, p)
                k2, q2 = f(x + dt / 2 * k1, uk, p), L(x + dt / 2 * k1, uk, p)
                k3, q3 = f(x + dt / 2 * k2, uk, p), L(x + dt / 2 * k2, uk, p)
                k4, q4 = f(x + dt * k3, uk, p), L(x + dt * k3, uk, p)
                x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
                cost = cost + dt / 6 * (q1 + 2 * q2 + 2 * q3 + q4)
            opti.subject_to(X[:, k + 1] == x)
            if pr.ng:
                opti.subject_to(opti.bounded(pr.g_lb, path(X[:, k], uk, p), pr.g_ub))
    else:
        tab = collocation_scheme(degree, scheme)
        d = tab.degree
        Zs = [opti.variable(pr.nx, d) for _ in range(N)]
        t_inner = (nodes[:-1, None] + (tf0 / N) * tab.tau[None, :]).ravel()
        z0 = guess.state(t_inner).reshape(N, d, pr.nx)
        for k in range(N):
            uk, Zk = U[:, k], Zs[k]
            points = [X[:, k]] + [Zk[:, j] for j in range(d)]
            for j in range(d):
                slope = sum(tab.C[r, j] * points[r] for r in range(d + 1))
                opti.subject_to(h * f(Zk[:, j], uk, p) - slope == 0)
                cost = cost + h * tab.B[j] * L(Zk[:, j], uk, p)
            opti.subject_to(sum(tab.D[r] * points[r] for r in range(d + 1)) == X[:, k + 1])
            if pr.ng:
                for j in [0] + [j + 1 for j in range(d) if tab.tau[j] < 1.0]:
                    opti.subject_to(opti.bounded(pr.g_lb, path(points[j], uk, p), pr.g_ub))
            opti.set_initial(Zk, np.clip(z0[k].T, pr.x_lb[:, None], pr.x_ub[:, None]))
    if pr.ng:
        opti.subject_to(opti.bounded(pr.g_lb, path(X[:, N], U[:, N - 1], p), pr.g_ub))
    if pr.nr:
        opti.subject_to(opti.bounded(pr.r_lb, pr.boundary(X[:, 0], X[:, N], T, p), pr.r_ub))
    _bound(opti, X, pr.x_lb, pr.x_ub)
    _bound(opti, U, pr.u_lb, pr.u_ub)
    _bound(opti, X[:, 0], *pr.x0_bounds())
    _bound(opti, X[:, N], *pr.xf_bounds())
    opti.minimize(pr.mayer(X[:, 0], X[:, N], T, p) + cost)

    x_guess = np.clip(guess.state(nodes).T, pr.x_lb[:, None], pr.x_ub[:, None])
    u_guess = guess.control(nodes[:-1] + 0.5 * tf0 / N).T
    opti.set_initial(X, x_guess)
    opti.set_initial(U, np.clip(u_guess, pr.u_lb[:, None], pr.u_ub[:, None]))
    if pr.free_time:
        opti.set_initial(T, tf0)
    opti.solver("ipopt", {"print_time": False, "record_time": True, "error_on_fail": False,
                          "detect_simple_bounds": DETECT_SIMPLE_BOUNDS},
                {"print_level": 0, "sb": "yes", **LINEAR_SOLVER, **(ipopt or {})})
    try:
        sol = opti.solve_limited()
        objective = float(sol.value(opti.f))
        stats = opti.stats()
    except RuntimeError as err:
        reason = (str(err).strip().splitlines() or [""])[0]
        objective, stats = float("nan"), {"return_status": f"exception: {type(err).__name__}: {reason}"}
    wall = time.perf_counter() - start
    cpu = time.process_time() - cpu_start
    solve = float(stats.get("t_wall_total", np.nan))
    status = str(stats.get("return_status", ""))
    return {"objective": objective, "iterations": int(stats.get("iter_count", 0)),
            "status": status, "success": bool(stats.get("success", False)),
            "build_seconds": wall - solve, "solve_seconds": solve, "wall_seconds": wall,
            "eval_seconds": sum(float(v) for k, v in stats.items() if k.startswith("t_wall_nlp_")),
            "cpu_seconds": cpu, "solve_cpu_seconds": float(stats.get("t_proc_total", np.nan))}


def main(argv=None) -> int:
    import argparse
    import statistics

    from fluid_ocp import ocp
    from fluid_ocp.problems import load_problem
    from fluid_ocp.problems.build import build

    ap = argparse.ArgumentParser(prog="python benchmarks/opti_baseline.py",
                                 description="Opti against the engine (IPOPT, fatrop) on one problem: "
                                 "CPU per solve and per iteration, and the ratios.")
    ap.add_argument("--problem", default="transfer-circle")
    ap.add_argument("--method", default="multiple-shooting", choices=("multiple-shooting", "collocation"))
    ap.add_argument("--intervals", type=int, default=100)
    ap.add_argument("--substeps", type=int, default=1, help="RK4 steps per interval (both sides)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--body", type=float, nargs=2, metavar=("A", "B"),
                    help="the problem with the elliptic body A, B of benchmarks/new_body.py")
    args = ap.parse_args(argv)
    spec = load_problem(args.problem)
    if args.body:
        import sys
        from pathlib import Path

        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from new_body import with_body

        spec = with_body(spec, *args.body)
    built = build(spec)
    sv = spec.solver
    ipopt = {"max_iter": sv["max_iter"]}
    runs = {"opti": [], "ipopt": [], "fatrop": []}
    for _ in range(args.repeats):                  # interleaved
        r = solve_opti(built.problem, args.method, args.intervals, guess=built.guess, substeps=args.substeps,
                       degree=sv["degree"], scheme=sv["scheme"], ipopt=ipopt)
        runs["opti"].append((r["objective"], r["iterations"], r["cpu_seconds"], r["solve_cpu_seconds"], r["status"],
                             None))
        for nlp in ("ipopt", "fatrop"):
            cpu = time.process_time()
            tr = ocp.make_transcription(built.problem, args.intervals, ocp.Discretization(
                method=args.method, degree=sv["degree"], scheme=sv["scheme"], substeps=args.substeps,
                compile=True))
            sol = tr.solve(built.guess, solver=ocp.SolverOptions(ipopt=ipopt, verify=False, nlp=nlp))
            cpu = time.process_time() - cpu
            t_proc = sol.stats["t_proc"]
            runs[nlp].append((sol.objective, sol.stats["iterations"], cpu, float(t_proc["t_proc_total"]),
                              sol.status, sum(v for k, v in t_proc.items() if k.startswith("t_proc_nlp_"))))
    print(f"{args.problem} {args.method} N={args.intervals} substeps={args.substeps}; CPU, medians of {args.repeats}")
    med = {}
    for side, rows in runs.items():
        f, it, _, _, status, _ = rows[0]
        total = statistics.median(r[2] for r in rows)
        per_it = statistics.median(1e3 * r[3] / max(r[1], 1) for r in rows)
        med[side] = (total, per_it)
        split = ""
        if rows[0][5] is not None:          # the engine's sides: evaluations + the solver's own work
            ev = statistics.median(1e3 * r[5] / max(r[1], 1) for r in rows)
            split = f" = eval {ev:6.3f} + solver {per_it - ev:6.3f}"
        print(f"  {side:<7} f={f:.8f} ({status}) {it:4d} it  solve+build {total:8.3f} s  {per_it:8.3f} ms/it{split}")
    for side in ("ipopt", "fatrop"):
        same = abs(runs[side][0][0] - runs["opti"][0][0]) <= 1e-6 * abs(runs["opti"][0][0])
        print(f"  Opti / {side:<7} per iteration {med['opti'][1] / med[side][1]:6.1f}x   per solve "
              f"{med['opti'][0] / med[side][0]:6.1f}x   ({'same optimum' if same else 'different local optimum'})")
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main())
