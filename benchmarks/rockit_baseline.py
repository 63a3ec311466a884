"""The same optimal control problem written with rockit (``pip install rockit-meco``).

rockit is the closest peer: an OCP layer over CasADi Opti. The problem data (dynamics,
bounds, p, objective) come from an :class:`ocp.OCP`, the initial guess from the same
:class:`ocp.Guess` sampled on rockit's grid, the IPOPT options are the ones passed in.
Everything else is rockit's default (no expansion, its own variable and constraint order).
"""
from __future__ import annotations

import time

import casadi as ca
import numpy as np

from fluid_ocp.ocp.guess import linear_guess
from fluid_ocp.ocp.solvers.ipopt import LINEAR_SOLVER  # the engine's MUMPS setting, for equal options


def available() -> str | None:
    """None when rockit can be imported, else the reason it cannot."""
    try:
        import rockit  # noqa: F401
    except Exception as exc:   # ImportError, or a broken install
        return f"{type(exc).__name__}: {exc}"
    return None


def solve_rockit(problem, method="multiple-shooting", intervals=50, guess=None, substeps=4,
                 degree=3, scheme="legendre", ipopt=None) -> dict:
    """Build and solve `problem` with rockit; same result fields as ``solve_opti``."""
    import rockit

    pr, N = problem, int(intervals)
    start = time.perf_counter()
    guess = linear_guess(pr) if guess is None else guess
    tf0 = float(np.clip(guess.tf, *pr.tf_bounds)) if pr.free_time else pr.tf
    ocp = rockit.Ocp(T=rockit.FreeTime(tf0) if pr.free_time else pr.tf)
    x = ocp.state(pr.nx)
    u = ocp.control(pr.nu)
    p = ocp.parameter(pr.n_p)
    ocp.set_value(p, pr.p)
    ocp.set_der(x, pr.dynamics(x, u, p))
    cost = pr.mayer(ocp.at_t0(x), ocp.at_tf(x), ocp.T, p)
    if not ca.MX(pr.lagrange(x, u, p)).is_zero():
        cost += ocp.integral(pr.lagrange(x, u, p))
    ocp.add_objective(cost)
    if pr.free_time:
        ocp.subject_to(pr.tf_bounds[0] <= (ocp.T <= pr.tf_bounds[1]))
    for i in range(pr.nu):
        ocp.subject_to(pr.u_lb[i] <= (u[i] <= pr.u_ub[i]))
    for i in range(pr.nx):
        if np.isfinite(pr.x_lb[i]):
            ocp.subject_to(x[i] >= pr.x_lb[i])
        if np.isfinite(pr.x_ub[i]):
            ocp.subject_to(x[i] <= pr.x_ub[i])
    for at, (lo, hi) in ((ocp.at_t0, pr.x0_bounds()), (ocp.at_tf, pr.xf_bounds())):
        for i in range(pr.nx):
            if lo[i] == hi[i]:
                ocp.subject_to(at(x[i]) == lo[i])
    if pr.ng:
        # at every node and (collocation) every collocation point, as the project does
        ocp.subject_to(pr.g_lb <= (pr.path(x, u, p) <= pr.g_ub),
                       grid="control" if method == "multiple-shooting" else "inf")
    if pr.nr:
        ocp.subject_to(pr.r_lb <= (pr.boundary(ocp.at_t0(x), ocp.at_tf(x), ocp.T, p) <= pr.r_ub))
    if method == "multiple-shooting":
        ocp.method(rockit.MultipleShooting(N=N, M=substeps, intg="rk"))
    else:
        ocp.method(rockit.DirectCollocation(N=N, degree=degree, scheme=scheme))
    nodes = np.linspace(0.0, tf0, N + 1)
    ocp.set_initial(x, np.clip(guess.state(nodes).T, pr.x_lb[:, None], pr.x_ub[:, None]))
    ocp.set_initial(u, np.clip(guess.control(nodes[:-1] + 0.5 * tf0 / N).T,
                               pr.u_lb[:, None], pr.u_ub[:, None]))
    ocp.solver("ipopt", {"print_time": False, "record_time": True, "error_on_fail": False,
                         "detect_simple_bounds": True,
                         "ipopt": {"print_level": 0, "sb": "yes", **LINEAR_SOLVER, **(ipopt or {})}})
    try:
        sol = ocp.solve_limited()
        objective = float(sol.value(cost))
        stats = sol.stats
    except Exception as err:   # rockit raises its own exception types
        reason = (str(err).strip().splitlines() or [""])[0]
        objective, stats = float("nan"), {"return_status": f"exception: {type(err).__name__}: {reason}"}
    wall = time.perf_counter() - start
    solve = float(stats.get("t_wall_total", np.nan))
    return {"objective": objective, "iterations": int(stats.get("iter_count", 0)),
            "status": str(stats.get("return_status", "")), "success": bool(stats.get("success", False)),
            "build_seconds": wall - solve, "solve_seconds": solve, "wall_seconds": wall,
            "eval_seconds": sum(float(v) for k, v in stats.items() if k.startswith("t_wall_nlp_"))}
