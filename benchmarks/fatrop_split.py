"""Where an iteration's time goes, IPOPT against fatrop, on the same transcription.

Run: python benchmarks/fatrop_split.py [--repeats 3] [--intervals 50 100 200 400]
     [--scaling 1000] [--sweep 21] [--sqp] [--robustness 6] [--problem NAME|FILE] [--body A B]

transfer-circle (or ``--problem``; ``--body A B``: its parameters and shell replaced by the
elliptic body of benchmarks/new_body.py), multiple shooting with ONE RK4 step per interval, the problem file's
straight-line start, both NLP solvers on the same transcription object (IPOPT with the
compiled structured derivatives of ocp.derivatives; fatrop on the stage-wise NLP of
ocp.fatrop with the same interval derivatives scattered into the stage layout,
ocp.stage_derivatives, or with ``--fatrop-derivatives casadi`` CasADi's AD of the stage NLP over
the compiled kernel with its derivatives, the route before). For each N, medians over the repeats of: iterations, ms per
iteration in all, of which evaluations (``t_*_nlp_*``) and the solver's own work (the rest),
each as process CPU time (``t_proc_*``; the machine may be loaded) and wall time. The fitted
exponent of the per-iteration cost in N is printed per solver and part.

``--sweep K``: the K-point Gamma sweep in [-1, 1] of ``python benchmarks/suite.py`` (N = 50), each point
started from the previous point's solution (IPOPT: warm start with multipliers; fatrop:
primal point, small barrier), iterations per point, and per point the active-set change from
the previous point's optimum (bounded variables that moved between at-lower, inside and
at-upper) with the mean iterations of the points that changed it little and much. ``--sqp``: the same warm-started
points with CasADi's sqpmethod and the hpipm QP solver on the stage layout.
``--robustness S``: the S-start multistart set of each named problem (``--problems``) with
each solver: starts converged and the optima reached.
"""
from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fluid_ocp import ocp  # noqa: E402
from fluid_ocp.ocp.guess import from_solution  # noqa: E402
from fluid_ocp.problems import load_problem  # noqa: E402
from fluid_ocp.problems.build import build  # noqa: E402

NLPS = ("ipopt", "fatrop")
#: A sweep point whose optimum differs from its neighbour's in at most this many bound
#: statuses counts as one whose active set changed little.
CHANGES_FEW = 5


def split(sol) -> dict:
    """ms per iteration: total, evaluations, solver; CPU and wall."""
    st, it = sol.stats, max(sol.stats["iterations"], 1)
    out = {"iterations": st["iterations"], "objective": sol.objective, "status": sol.status}
    for clock, times in (("cpu", st.get("t_proc", {})), ("wall", st["t_wall"])):
        prefix = "t_proc_" if clock == "cpu" else "t_wall_"
        total = float(times.get(prefix + "total", np.nan))
        ev = sum(v for k, v in times.items() if k.startswith(prefix + "nlp_"))
        out[clock] = {"total": 1e3 * total / it, "eval": 1e3 * ev / it, "solver": 1e3 * (total - ev) / it}
    return out


def median_split(rows):
    out = dict(rows[0])
    for clock in ("cpu", "wall"):
        out[clock] = {k: statistics.median(r[clock][k] for r in rows) for k in ("total", "eval", "solver")}
    return out


def grid(problem, guess, intervals, repeats, fatrop_derivatives="structured"):
    results = {nlp: [] for nlp in NLPS}
    for n in intervals:
        tr = ocp.make_transcription(problem, n, ocp.Discretization(substeps=1, compile=True))
        runs = {nlp: [] for nlp in NLPS}
        for _ in range(repeats):
            for nlp in NLPS:                      # interleaved
                options = ocp.SolverOptions(nlp=nlp, verify=False, fatrop_derivatives=fatrop_derivatives)
                runs[nlp].append(split(tr.solve(guess, solver=options)))
        for nlp in NLPS:
            r = median_split(runs[nlp])
            results[nlp].append(r)
            c, w = r["cpu"], r["wall"]
            print(f"N={n:<5d} {nlp:<7} {r['iterations']:4d} it  f={r['objective']:.8f} ({r['status']})  "
                  f"CPU ms/it {c['total']:7.3f} = eval {c['eval']:7.3f} + solver {c['solver']:6.3f}   "
                  f"wall {w['total']:7.3f} = {w['eval']:7.3f} + {w['solver']:6.3f}", flush=True)
    if len(set(intervals)) < 2:        # an exponent needs two grids at least
        return results
    print("\nexponent of CPU ms/iteration in N (least squares on log-log):")
    for nlp in NLPS:
        parts = {part: float(np.polyfit(np.log(intervals), np.log([r["cpu"][part] for r in results[nlp]]), 1)[0])
                 for part in ("total", "eval", "solver")}
        print(f"  {nlp:<7} total {parts['total']:.2f}  evaluations {parts['eval']:.2f}  solver {parts['solver']:.2f}")
    return results


def bound_status(w, lb, ub, rtol=1e-6):
    """-1 at the lower bound, +1 at the upper, 0 inside (within rtol of the bounds' span)."""
    tol = rtol * np.maximum(1.0, np.where(np.isfinite(ub - lb), ub - lb, 1.0))
    return np.where(w - lb <= tol, -1, np.where(ub - w <= tol, 1, 0))


def active_changes(tr, w_from, w_to) -> int:
    """Bounded variables of `tr` whose :func:`bound_status` differs between two points."""
    bounded = (np.isfinite(tr.lbw) | np.isfinite(tr.ubw)) & (tr.lbw < tr.ubw)
    a, b = (bound_status(w, tr.lbw, tr.ubw)[bounded] for w in (w_from, w_to))
    return int(np.count_nonzero(a != b))


def changes_summary(changes, iterations) -> str:
    """How the iterations go with the active-set changes (None = no change counted there)."""
    pairs = np.array([(c, k) for c, k in zip(changes, iterations) if c is not None], float)
    if len(pairs) < 3:
        return "too few points to compare iterations with active-set changes"
    c, k = pairs.T
    few, many = k[c <= CHANGES_FEW], k[c > CHANGES_FEW]
    corr = np.corrcoef(c, k)[0, 1] if c.std() > 0 and k.std() > 0 else np.nan   # nan: one is constant
    mean = lambda v: np.mean(v) if v.size else np.nan      # noqa: E731
    return (f"correlation with active-set changes {corr:.2f}; mean {mean(few):.1f} over the "
            f"{few.size} points with <= {CHANGES_FEW} changes, {mean(many):.1f} over the "
            f"{many.size} with more")


def sweep(points, sqp=False):
    gammas = np.linspace(-1.0, 1.0, points)
    print(f"\nGamma sweep, {points} points in [-1, 1], transfer-circle ms N=50, 1 RK4 step, "
          "each point from the previous solution:")
    kinds = list(NLPS) + (["sqp-hpipm"] if sqp else [])
    for kind in kinds:
        guess, iters, statuses, cpu, objectives, changes = None, [], [], [], [], []
        for g in gammas:
            built = build(load_problem("transfer-circle").with_overrides({"parameters.Gamma": float(g)}))
            tr = ocp.make_transcription(built.problem, 50, ocp.Discretization(substeps=1, compile=True))
            start = built.guess if guess is None else guess
            if kind == "sqp-hpipm":
                from sqp_hpipm import solve_sqp   # noqa: E402  (benchmarks/sqp_hpipm.py)
                sol = solve_sqp(tr, start)
            else:
                sol = tr.solve(start, solver=ocp.SolverOptions(nlp=kind, verify=False))
            iters.append(sol.stats["iterations"])
            changes.append(active_changes(tr, guess.w, sol.w) if guess is not None and sol.success
                           else None)
            statuses.append(sol.status)
            objectives.append(sol.objective)
            cpu.append(sol.stats.get("t_proc", {}).get("t_proc_total", np.nan))
            guess = from_solution(sol) if sol.success else guess
        warm = iters[1:]
        print(f"  {kind:<10} iterations per warm point: mean {np.mean(warm):.1f}, median {np.median(warm):.1f}, "
              f"max {max(warm)}; cold first point {iters[0]}; solved {statuses.count('solved')}/{points}; "
              f"CPU {np.nansum(cpu):.2f} s")
        print(f"  {'':<10} per point: {iters}")
        print(f"  {'':<10} objectives: {' '.join(f'{f:.6f}' for f in objectives)}")
        print(f"  {'':<10} active-set changes from the previous optimum: {changes[1:]}")
        print(f"  {'':<10} {changes_summary(changes[1:], warm)}")


def robustness(names, starts):
    """The multistart set of each named problem (its own starts), solved by both NLP solvers."""
    from fluid_ocp.problems.solve import solve as solve_spec

    print(f"\nmultistart sets ({starts} starts each, the problem files' grids and RK4 steps):")
    for name in names:
        for nlp in NLPS:
            spec = load_problem(name).with_overrides({"solver.nlp": nlp})
            rec = solve_spec(spec, starts=starts).record
            ms = rec["multistart"] or {"statuses": [rec["status"]], "objectives": [rec["objective"]]}
            ok = [f for f, st in zip(ms["objectives"], ms["statuses"]) if st in ("solved", "acceptable")]
            print(f"  {name:<16} {nlp:<7} converged {len(ok)}/{len(ms['statuses'])}  best "
                  f"{min(ok) if ok else float('nan'):.8f}  optima {sorted(round(f, 6) for f in ok)}", flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--intervals", type=int, nargs="*", default=[50, 100, 200, 400])
    ap.add_argument("--scaling", type=int, nargs="*", default=[], help="extra N for the exponent")
    ap.add_argument("--sweep", type=int, default=0)
    ap.add_argument("--fatrop-derivatives", choices=("structured", "casadi"), default="structured")
    ap.add_argument("--sqp", action="store_true")
    ap.add_argument("--robustness", type=int, default=0, metavar="STARTS",
                    help="multistart sets of the named problems with both solvers")
    ap.add_argument("--problems", nargs="+", default=["transfer-circle", "transfer-gamma0",
                                                      "transfer-slider", "hold-circle"])
    ap.add_argument("--problem", default="transfer-circle", help="the problem of the grid")
    ap.add_argument("--body", type=float, nargs=2, metavar=("A", "B"),
                    help="the grid's problem with the elliptic body A, B of benchmarks/new_body.py")
    args = ap.parse_args(argv)
    from new_body import with_body          # noqa: E402  (benchmarks/new_body.py)

    spec = load_problem(args.problem)
    built = build(with_body(spec, *args.body) if args.body else spec)
    label = Path(args.problem).stem + (f" (body a={args.body[0]:g} b={args.body[1]:g})" if args.body else "")
    print(f"{label}, multiple shooting, 1 RK4 step per interval; medians of", args.repeats)
    if args.intervals or args.scaling:
        grid(built.problem, built.guess, args.intervals + args.scaling, args.repeats,
             args.fatrop_derivatives)
    if args.robustness:
        robustness(args.problems, args.robustness)
    if args.sweep:
        sweep(args.sweep, args.sqp)


if __name__ == "__main__":
    main()
