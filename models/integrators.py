"""DOP853 on any right-hand side: the integrators of the full and reduced models' simulations.

SciPy's DOP853 (rtol <= 1e-10); piecewise-constant controls are integrated interval by interval
so that no step straddles a jump. This module imports no model, so that ``models.full`` (its
``simulate``) and ``models.simulate`` (which builds on ``models.full`` and ``models.reduced``)
can both use it without an import cycle.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp


#: Right-hand-side evaluations per control interval, on average, that integrate_piecewise may
#: spend (a normal interval takes a few hundred): dynamics too fast for DOP853 at these
#: tolerances raise instead of running for hours.
RHS_CALLS_PER_INTERVAL = 5000


def integrate(f, y0, t_eval, rtol: float = 1e-11, atol: float = 1e-12, budget=None):
    """Integrate y' = f(t, y) (f may return a CasADi DM) and sample it at t_eval.

    `budget`: a one-element list of right-hand-side evaluations left (decremented); running
    out raises RuntimeError.
    """
    t_eval = np.asarray(t_eval, dtype=float)
    if t_eval[-1] == t_eval[0]:            # an empty span: solve_ivp would return no states
        return t_eval, np.tile(np.asarray(y0, dtype=float), (t_eval.size, 1))

    def rhs(t, y):
        if budget is not None:
            budget[0] -= 1
            if budget[0] < 0:
                raise RuntimeError(f"integration stopped at t = {t:.6g}: too many steps "
                                   "(dynamics too fast for the tolerances)")
        dy = np.asarray(f(t, y), dtype=float).ravel()
        if not np.all(np.isfinite(dy)):   # DOP853 would shrink its step forever on NaN
            raise FloatingPointError(f"non-finite right-hand side at t = {t:.6g}")
        return dy

    sol = solve_ivp(rhs, (t_eval[0], t_eval[-1]),
                    np.asarray(y0, dtype=float), method="DOP853", t_eval=t_eval,
                    rtol=rtol, atol=atol)
    if sol.status != 0:
        raise RuntimeError(f"integration failed: {sol.message}")
    return sol.t, sol.y.T


def integrate_piecewise(f, y0, t_grid, U, samples: int = 2, rtol: float = 1e-11, atol: float = 1e-12):
    """Integrate y' = f(y, u_k) with u = U[k] held on [t_grid[k], t_grid[k+1]].

    Returns (t, y) sampled at ``samples`` points per interval (the node values included once)
    and the node states (len(t_grid), ny).
    """
    t_grid, U = np.asarray(t_grid, float), np.atleast_2d(np.asarray(U, float))
    y = np.asarray(y0, dtype=float)
    ts, ys, nodes = [t_grid[:1]], [y[None, :]], [y]
    budget = [RHS_CALLS_PER_INTERVAL * max(len(t_grid) - 1, 1)]
    for k in range(len(t_grid) - 1):
        t_k = np.linspace(t_grid[k], t_grid[k + 1], samples + 1)
        _, yk = integrate(lambda t, x, u=U[k]: f(x, u), y, t_k, rtol=rtol, atol=atol, budget=budget)
        y = yk[-1]
        ts.append(t_k[1:]), ys.append(yk[1:]), nodes.append(y)
    return np.concatenate(ts), np.vstack(ys), np.vstack(nodes)
