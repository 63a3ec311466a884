"""Warm-started sweep chains under other IPOPT warm-start options and start predictors.

Run: python benchmarks/warm_sweep_scan.py [--problem transfer-circle] [--gamma -1:1:21]
     [--intervals 50] [--predictor none tf secant newton] [--ipopt JSON ...]
     [--sqp QPSOL:CONVEXIFY ... [--sqp-points 1]] [--trace K] [--oracle] [--full-model]

The chain of ``python benchmarks/fatrop_split.py --sweep``: multiple shooting with one RK4 step
per interval, compiled kernels, the first point solved cold from the problem file's start and
every later point from the previous point's solution (primal point and multipliers, the
engine's IPOPT warm start ``ocp.solvers.ipopt.WARM_START`` updated by each ``--ipopt`` JSON
dictionary, ``{}`` = the defaults). For each predictor and option set it prints the IPOPT
iterations per warm point (mean, median, max), the points solved, the sum of the objectives
(a different sum: another branch was followed) and how the iterations go with the active-set
change between neighbouring optima (``fatrop_split.active_changes``).

Predictors of the start of point k + 1 from the solutions at k - 1 and k (the multipliers are
point k's):

- ``none``: point k's solution;
- ``tf``: the same with the final time extrapolated, 2 tf_k - tf_{k-1};
- ``secant``: every variable extrapolated, 2 w_k - w_{k-1}, clipped to the bounds;
- ``newton``: one Newton step on the KKT conditions of the NEW problem from point k's
  primal-dual solution with point k's active set held (the bounds and inequality rows whose
  multiplier exceeds 1e-6 are equalities, the rest dropped), clipped to the bounds: a
  first-order (tangent) predictor, built on CasADi's AD of the whole NLP (slow to build; a
  measurement, not a solver). Its extra linear solve is not counted in the iterations.

``--sqp QPSOL:CONVEXIFY``: CasADi's ``sqpmethod`` on the first ``--sqp-points`` warm points
instead (each from IPOPT's solution of the point before, primal-dual), with the QP solver QPSOL
on the whole NLP (qrqp, qpoases, osqp, daqp, proxqp, ...) or ``hpipm`` on the stage layout
(``benchmarks/sqp_hpipm.py``), and sqpmethod's ``convexify_strategy`` CONVEXIFY: its status,
iterations and objective against IPOPT's.

``--oracle``: how far IPOPT's warm-start options could go on this chain at best. Every warm
point is started from the default chain's previous solution and solved with each of the
:data:`ORACLE_GRID` settings (mu_init x warm-start pushes x mu_strategy); a setting counts at a
point only if it ends solved at the default's objective or lower (relative 1e-6). It prints per
point the default's iterations, the fewest over the grid and the setting that gave them, the mean
of both, and the correlation of the iterations with the start's KKT residual on the new problem
(:func:`start_residual`), the one figure a rule could choose the setting by before solving.

``--full-model``: each warm point's solution checked on the full momentum-form model
(``problems.solve.outcome``), its largest deviation printed per point.

``--trace K``: IPOPT's own iteration log of warm point K (1 = the second grid point) in each
chain, e.g. its regularization column ``lg(rg)``.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import casadi as ca
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fatrop_split import active_changes, changes_summary  # noqa: E402
from fluid_ocp import ocp  # noqa: E402
from fluid_ocp.ocp.guess import from_solution  # noqa: E402
from fluid_ocp.problems import load_problem  # noqa: E402
from fluid_ocp.problems.build import build  # noqa: E402

PREDICTORS = ("none", "tf", "secant", "newton")
UNVERIFIED = ocp.SolverOptions(verify=False)
#: |multiplier| above which a bound or inequality row counts as active in the Newton predictor
ACTIVE_MULTIPLIER = 1e-6


#: the --oracle grid: mu_init, the five warm_start_*_push/frac options, mu_strategy
ORACLE_GRID = {"mu_init": (1e-9, 1e-7, 1e-5, 1e-3, 1e-2, 1e-1), "push": (1e-9, 1e-6, 1e-3, 1e-1),
               "mu_strategy": ("adaptive", "monotone")}
PUSHES = ("warm_start_bound_push", "warm_start_bound_frac", "warm_start_slack_bound_push",
          "warm_start_slack_bound_frac", "warm_start_mult_bound_push")


def transcriptions(name, gammas, intervals):
    out = []
    for g in gammas:
        built = build(load_problem(name).with_overrides({"parameters.Gamma": float(g)}))
        out.append((built, ocp.make_transcription(built.problem, intervals,
                                                  ocp.Discretization(substeps=1, compile=True))))
    return out


def _kkt_function(tr):
    """(w, p, lam_g) -> g, grad f, jac g, hess of the Lagrangian: CasADi's AD of the NLP."""
    if getattr(tr, "_scan_kkt", None) is None:
        nlp = tr.nlp
        lam = ca.MX.sym("lam", nlp["g"].shape[0])
        lag = nlp["f"] + ca.dot(lam, nlp["g"])
        tr._scan_kkt = ca.Function("kkt", [nlp["x"], nlp["p"], lam], [
            nlp["g"], ca.gradient(nlp["f"], nlp["x"]), ca.jacobian(nlp["g"], nlp["x"]),
            ca.hessian(lag, nlp["x"])[0]])
    return tr._scan_kkt


def newton_predictor(tr, guess):
    """One Newton step of `tr`'s KKT system from `guess`'s primal-dual point, active set held."""
    w, lam_x, lam_g = (np.asarray(v, float) for v in (guess.w, guess.lam_x, guess.lam_g))
    g, grad_f, jac, hess = (v.full() for v in _kkt_function(tr)(w, tr.problem.p, lam_g))
    g, grad_f = g.ravel(), grad_f.ravel()
    jac, hess = sp.csr_matrix(jac), sp.csr_matrix(hess)
    near = lambda gap, v: gap < 1e-6 * (1.0 + np.abs(v))     # noqa: E731
    at_lo = near(w - tr.lbw, w) & (lam_x < -ACTIVE_MULTIPLIER)
    at_hi = near(tr.ubw - w, w) & (lam_x > ACTIVE_MULTIPLIER)
    fixed = at_lo | at_hi | (tr.lbw == tr.ubw)
    row_hi = near(tr.ubg - g, g) & (lam_g > ACTIVE_MULTIPLIER)
    active = (tr.lbg == tr.ubg) | row_hi | (near(g - tr.lbg, g) & (lam_g < -ACTIVE_MULTIPLIER))
    dw_fixed = (np.where(at_hi, tr.ubw, np.where(fixed, tr.lbw, w)) - w)[fixed]
    free = ~fixed
    target = np.where(row_hi, tr.ubg, tr.lbg)[active]
    kkt = sp.bmat([[hess[free][:, free], jac[active][:, free].T],
                   [jac[active][:, free], None]], format="csc")
    rhs = np.concatenate([-grad_f[free] - hess[free][:, fixed] @ dw_fixed,
                          -(g[active] - target) - jac[active][:, fixed] @ dw_fixed])
    step = spla.spsolve(kkt, rhs)
    if not np.all(np.isfinite(step)):
        return guess
    dw = np.zeros_like(w)
    dw[free], dw[fixed] = step[:free.sum()], dw_fixed
    new_lam_g = np.zeros_like(lam_g)
    new_lam_g[active] = step[free.sum():]
    new_lam_x = np.zeros_like(lam_x)
    new_lam_x[fixed] = -(grad_f + jac.T @ new_lam_g + hess @ dw)[fixed]
    return replace(guess, w=np.clip(w + dw, tr.lbw, tr.ubw), lam_x=new_lam_x, lam_g=new_lam_g)


def _sign_error(mult, value, lo, hi):
    """Complementarity: a multiplier > 0 needs value at hi, < 0 at lo (the CasADi convention)."""
    with np.errstate(invalid="ignore"):
        up = np.where(mult > 0, np.minimum(mult, np.abs(hi - value)), 0.0)
        down = np.where(mult < 0, np.minimum(-mult, np.abs(value - lo)), 0.0)
    err = np.nan_to_num(np.maximum(up, down), nan=0.0, posinf=0.0)
    return np.where(lo == hi, 0.0, err)


def kkt_residual(grad, jac, g, w, lam_g, lam_x, lbw, ubw, lbg, ubg) -> float:
    """max |grad f + J' lam_g + lam_x|, row and bound violation, complementarity (max-norm)."""
    parts = [np.abs(grad + jac.T @ lam_g + lam_x),
             np.maximum(0.0, np.maximum(lbg - g, g - ubg)), np.maximum(0.0, np.maximum(lbw - w, w - ubw)),
             _sign_error(lam_x, w, lbw, ubw), _sign_error(lam_g, g, lbg, ubg)]
    return float(max(np.max(v, initial=0.0) for v in parts))


def start_residual(tr, guess):
    """The KKT residual of `tr` at `guess` (:func:`kkt_residual`: stationarity, row and bound
    violation, complementarity)."""
    if getattr(tr, "_scan_residual", None) is None:
        nlp = tr.nlp
        tr._scan_residual = ca.Function("residual", [nlp["x"], nlp["p"]], [
            nlp["g"], ca.gradient(nlp["f"], nlp["x"]), ca.jacobian(nlp["g"], nlp["x"])])
    w, lam_x, lam_g = (np.asarray(v, float) for v in (guess.w, guess.lam_x, guess.lam_g))
    g, grad_f, jac = (v.full() for v in tr._scan_residual(w, tr.problem.p))
    return kkt_residual(grad_f.ravel(), jac, g.ravel(), w, lam_g, lam_x, tr.lbw, tr.ubw, tr.lbg, tr.ubg)


def oracle_settings():
    for mu in ORACLE_GRID["mu_init"]:
        for push in ORACLE_GRID["push"]:
            for strategy in ORACLE_GRID["mu_strategy"]:
                yield (mu, push, strategy), {"mu_init": mu, "mu_strategy": strategy,
                                             **{name: push for name in PUSHES}}


def oracle(trs, cold, gammas):
    """The fewest iterations over ORACLE_GRID per warm point, from the default chain's starts."""
    guess, default, fewest, residuals = from_solution(cold), [], [], []
    for point, (_, tr) in enumerate(trs[1:], start=1):
        ref = tr.solve(guess, solver=UNVERIFIED)
        best, best_key = ref.stats["iterations"] if ref.success else np.inf, "default"
        for key, options in oracle_settings():
            sol = tr.solve(guess, solver=ocp.SolverOptions(verify=False, ipopt=options))
            if (sol.success and ref.success and sol.objective <= ref.objective * (1 + 1e-6)
                    and sol.stats["iterations"] < best):
                best, best_key = sol.stats["iterations"], key
        residuals.append(start_residual(tr, guess))
        default.append(ref.stats["iterations"])
        fewest.append(best)
        print(f"  Gamma {gammas[point]:+.2f}: start residual {residuals[-1]:.1e}, default "
              f"{default[-1]} iterations, fewest {best} with (mu_init, push, mu_strategy) = "
              f"{best_key}", flush=True)
        guess = from_solution(ref) if ref.success else guess
    corr = np.corrcoef(np.log(residuals), default)[0, 1]
    print(f"  oracle over {len(list(oracle_settings()))} settings: mean {np.mean(fewest):.1f} "
          f"iterations per warm point against the default's {np.mean(default):.1f}; correlation "
          f"of the default's iterations with log(start residual) {corr:.2f}")
    return default, fewest


def predict(kind, tr, guess, before):
    """The start of the next point (`guess`: the last solution, `before`: the one before it)."""
    if kind == "newton":
        return newton_predictor(tr, guess)
    if kind == "none" or before is None:
        return guess
    now, then = tr.w_layout.unpack_num(guess.w), tr.w_layout.unpack_num(before.w)
    keys = ("tf",) if kind == "tf" else tuple(now)
    now = {k: (2 * now[k] - then[k]) if k in keys else now[k] for k in now}
    return replace(guess, w=np.clip(tr.w_layout.pack_num(**now), tr.lbw, tr.ubw))


def full_model_deviation(built, sol, intervals):
    """The full momentum-form model's largest deviation from `sol` (problems.solve.outcome)."""
    from fluid_ocp.problems.solve import outcome

    record = outcome(built, sol, method="multiple-shooting", intervals=intervals, degree=3,
                     starts=1).record
    return record["verification"].get("full_model_max_deviation", float("nan"))


def chain(trs, cold, kind, ipopt, trace=None, full_model=False):
    """The warm chain: per warm point its iterations, objective, status, active-set changes, and
    notes (the full-model deviation)."""
    guess, before = from_solution(cold), None
    iterations, objectives, statuses, changes, notes = [], [], [], [], []
    for point, (built, tr) in enumerate(trs[1:], start=1):
        loud = point == trace
        sol = tr.solve(predict(kind, tr, guess, before), solver=ocp.SolverOptions(
            verify=False, verbose=loud, ipopt={**ipopt, **({"print_level": 5} if loud else {})}))
        iterations.append(sol.stats["iterations"])
        objectives.append(sol.objective)
        statuses.append(sol.status)
        changes.append(active_changes(tr, guess.w, sol.w) if sol.success else None)
        note = {}
        if full_model:
            note["full_model"] = full_model_deviation(built, sol, tr.intervals)
        notes.append(note)
        if sol.success:
            before, guess = guess, from_solution(sol)
    return iterations, objectives, statuses, changes, notes


SQP_MAX_ITER = 200
#: QP solvers' own options: quiet, and a failure is a status, not an exception
QP_OPTIONS = {"qrqp": {"print_iter": False, "print_header": False, "print_info": False},
              "qpoases": {"printLevel": "none"}, "osqp": {"osqp": {"verbose": False}}}


def sqp_solve(tr, guess, qpsol, convexify):
    """sqpmethod from `guess` on `tr`: (status, iterations, objective); never raises."""
    if qpsol == "hpipm":
        from sqp_hpipm import solve_sqp   # noqa: E402  (benchmarks/sqp_hpipm.py)
        sol = solve_sqp(tr, guess, max_iter=SQP_MAX_ITER, convexify=convexify)
        return sol.stats.get("return_status", sol.status), sol.stats["iterations"], sol.objective
    solver = ca.nlpsol("sqp", "sqpmethod", tr.nlp, {
        "qpsol": qpsol, "qpsol_options": {"error_on_fail": False, **QP_OPTIONS.get(qpsol, {})},
        "max_iter": SQP_MAX_ITER, "print_header": False, "print_iteration": False,
        "print_status": False, "print_time": False, "error_on_fail": False,
        "convexify_strategy": convexify})
    try:
        out = solver(x0=guess.w, p=tr.problem.p, lbx=tr.lbw, ubx=tr.ubw, lbg=tr.lbg, ubg=tr.ubg,
                     lam_x0=guess.lam_x, lam_g0=guess.lam_g)
    except RuntimeError as err:
        return f"exception: {str(err).splitlines()[-1]}", 0, float("nan")
    try:
        stats = solver.stats()
    except RuntimeError:      # sqpmethod that stopped inside its first QP keeps no stats
        return "no stats (stopped in the first QP)", 0, float(out["f"])
    return stats["return_status"], stats["iter_count"], float(out["f"])


def sqp_points(trs, cold, qpsol, convexify, points):
    guess = from_solution(cold)
    for point, (_, tr) in enumerate(trs[1:points + 1], start=1):
        start = time.perf_counter()
        status, iterations, objective = sqp_solve(tr, guess, qpsol, convexify)
        seconds = time.perf_counter() - start
        ref = tr.solve(guess, solver=UNVERIFIED)
        print(f"  sqp {qpsol}:{convexify}, warm point {point}: {status}, {iterations} "
              f"iterations, objective {objective:.6f}, {seconds:.2f} s wall (with building the "
              f"solver); IPOPT {ref.objective:.6f} in {ref.stats['iterations']}, "
              f"{ref.stats['t_solve']:.3f} s", flush=True)
        guess = from_solution(ref)


def report(label, iterations, objectives, statuses, changes, notes, gammas):
    k = np.asarray(iterations, float)
    print(f"  {label}: mean {k.mean():.1f}, median {np.median(k):.1f}, max {int(k.max())}; "
          f"solved {statuses.count('solved')}/{len(statuses)}; sum of objectives "
          f"{np.nansum(objectives):.4f}; {changes_summary(changes, iterations)}", flush=True)
    print(f"    per point: {iterations}")
    deviations = [note["full_model"] for note in notes if "full_model" in note]
    if deviations:
        print(f"    full-model deviation per point: {' '.join(f'{d:.2g}' for d in deviations)}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--problem", default="transfer-circle")
    ap.add_argument("--gamma", default="-1:1:21", help="START:STOP:COUNT")
    ap.add_argument("--intervals", type=int, default=50)
    ap.add_argument("--predictor", nargs="+", choices=PREDICTORS, default=["none"])
    ap.add_argument("--ipopt", nargs="+", default=["{}"], help="JSON dictionaries of IPOPT options")
    ap.add_argument("--sqp", nargs="+", default=[], metavar="QPSOL:CONVEXIFY")
    ap.add_argument("--sqp-points", type=int, default=1)
    ap.add_argument("--trace", type=int, default=None, metavar="K")
    ap.add_argument("--full-model", action="store_true",
                    help="check every warm point's solution on the full momentum-form model")
    ap.add_argument("--oracle", action="store_true",
                    help="the fewest iterations over a grid of warm-start settings per point")
    args = ap.parse_args(argv)
    start, stop, count = args.gamma.split(":")
    gammas = np.linspace(float(start), float(stop), int(count))
    trs = transcriptions(args.problem, gammas, args.intervals)
    cold = trs[0][1].solve(trs[0][0].guess, solver=UNVERIFIED)
    print(f"{args.problem}, Gamma {args.gamma}, N = {args.intervals}, one RK4 step; first point "
          f"cold: {cold.status}, {cold.objective:.6f} in {cold.stats['iterations']} iterations")
    if args.oracle:
        oracle(trs, cold, gammas)
        return
    for spec in args.sqp:
        qpsol, _, convexify = spec.partition(":")
        sqp_points(trs, cold, qpsol, convexify or "regularize", args.sqp_points)
    if args.sqp:
        return
    for kind in args.predictor:
        for options in args.ipopt:
            report(f"predictor {kind}, ipopt {options}",
                   *chain(trs, cold, kind, json.loads(options), args.trace, args.full_model), gammas)


if __name__ == "__main__":
    main()
