"""Independent verification: re-simulate the solution's controls with DOP853 (:mod:`ocp.integrators`)."""

from __future__ import annotations

from typing import Any, Dict

import numpy as np

from .integrators import IntegrationFailed, dop853
from .numeric import numeric

__all__ = ["verify", "simulate_interval"]

RTOL, ATOL = 1e-10, 1e-12
#: Right-hand-side evaluations a verification may spend per interval on average (a normal
#: interval takes a few hundred): dynamics too fast or stiff for DOP853 at RTOL end as a failed
#: re-simulation (NaN) instead of running for hours.
RHS_CALLS_PER_INTERVAL = 3000


def simulate_interval(problem, x_start, u, t0, t1, rtol=RTOL, atol=ATOL, dynamics=None,
                      budget=None) -> np.ndarray:
    """State at `t1` from `x_start` at `t0` under the control `u` (DOP853,
    :func:`ocp.integrators.dop853`): a constant vector, or a callable ``u(t) -> (nu,)``.

    `dynamics`: ``numeric(problem.dynamics)`` when the caller has one already. `budget`: a
    one-element list of right-hand-side evaluations left (shared between calls, decremented);
    when it runs out the result is NaN, as it is for non-finite dynamics or a failed integration.
    """
    f, p = dynamics or numeric(problem.dynamics), problem.p
    u = u if callable(u) else np.asarray(u, dtype=float)
    if t1 <= t0:
        return np.asarray(x_start, dtype=float)
    if not np.all(np.isfinite(x_start)):
        return np.full(np.size(x_start), np.nan)
    try:
        sim = dop853(lambda t, x: f(x, u(t) if callable(u) else u, p), x_start, t0, t1, rtol, atol,
                     budget)
    except IntegrationFailed:
        return np.full(np.size(x_start), np.nan)
    return sim.y[:, -1]


def _violation(value, lo, hi) -> float:
    """Largest bound violation (0 if inside, inf if not finite)."""
    value = np.asarray(value, dtype=float)
    if value.size == 0:
        return 0.0
    if not np.all(np.isfinite(value)):
        return float("inf")
    return float(max(0.0, np.max(lo - value), np.max(value - hi)))


def _interval_control(solution, t0, t1):
    """The control polynomial of the interval [t0, t1] (its right end is not the next one's)."""
    last = t0 + (1 - 1e-12) * (t1 - t0)
    return lambda t: solution.control(float(np.clip(t, t0, last)))


def verify(problem, solution, rtol: float = RTOL, atol: float = ATOL) -> Dict[str, Any]:
    """Re-simulate a solution's controls independently of its transcription.

    Parameters
    ----------
    problem : OCP
    solution : Solution
        Provides node times ``t``, node states ``x`` and controls ``u``.
    rtol, atol : float
        Tolerances of ``solve_ivp(method="DOP853")``.

    Returns
    -------
    dict
        ``max_defect``: max over intervals of the inf-norm difference between the
        simulation started at the NLP node state and the next NLP node;
        ``interval_defects`` and ``interval_defects_rel`` (divided by
        ``1 + |x_{k+1}|_inf``) per interval (lists); ``max_defect_global``: one run from
        x(0) over the whole horizon against the nodes; ``terminal_violation``
        of the re-simulated end state against the xf bounds
        (``terminal_bound_violation``) and the boundary function
        (``boundary_violation``); ``x_end`` the re-simulated end state.
    """
    t, x, u = solution.t, solution.x, solution.u
    n = u.shape[0]
    local = np.full(n, np.inf)
    x_sim = x[0].astype(float)
    global_defect = 0.0
    finite = np.all(np.isfinite(x)) and np.all(np.isfinite(u)) and np.all(np.isfinite(t))
    f = numeric(problem.dynamics)
    budget = [RHS_CALLS_PER_INTERVAL * max(n, 1)]
    for k in range(n if finite else 0):
        uk = u[k] if solution.dense_control is None else _interval_control(solution, t[k], t[k + 1])
        end = simulate_interval(problem, x[k], uk, t[k], t[k + 1], rtol, atol, f, budget)
        local[k] = np.max(np.abs(end - x[k + 1]))
        if np.all(np.isfinite(x_sim)):
            x_sim = simulate_interval(problem, x_sim, uk, t[k], t[k + 1], rtol, atol, f, budget)
        global_defect = max(global_defect, float(np.max(np.abs(x_sim - x[k + 1]))))
    if not finite:
        x_sim = np.full(problem.nx, np.nan)
    local = np.where(np.isfinite(local), local, np.inf)
    global_defect = global_defect if np.all(np.isfinite(x_sim)) else float("inf")
    scale = 1.0 + np.max(np.abs(x[1:]), axis=1) if finite else np.ones(n)
    bound_violation = _violation(x_sim, problem.xf_lb, problem.xf_ub)
    if np.all(np.isfinite(x_sim)):
        residual = np.array(problem.boundary(x[0], x_sim, solution.tf, problem.p)).ravel()
        boundary_violation = _violation(residual, problem.r_lb, problem.r_ub)
    else:
        boundary_violation = float("inf")
    return {
        "max_defect": float(np.max(local)),
        "max_defect_global": float(global_defect),
        "interval_defects": local.tolist(),
        "interval_defects_rel": (local / scale).tolist(),
        "terminal_violation": max(bound_violation, boundary_violation),
        "terminal_bound_violation": bound_violation,
        "boundary_violation": boundary_violation,
        "x_end": np.asarray(x_sim, dtype=float).tolist(),
    }
