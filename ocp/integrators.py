"""The engine's integrators: the classical RK4 step, written once, and DOP853 with one way to fail.

:func:`rk4` is the step on whatever the right-hand side returns: CasADi MX inside the
multiple-shooting kernel (:func:`rk4_step`, with the Lagrange quadrature), SX in the fixed-step
guess (:func:`rk4_steps`), NumPy arrays in :func:`ocp.guess.target_miss`. :func:`dop853` is
SciPy's DOP853 with the checks every caller needs (a non-finite right-hand side, a budget of
evaluations, a failed integration), each raised as :class:`IntegrationFailed`, so that
:mod:`ocp.verify` turns it into NaN and :func:`ocp.guess.simulate_guess` into a ValueError.
(``models/integrators.py`` is the models' own: the layers keep ``ocp`` apart from ``models``.)
"""

from __future__ import annotations

import weakref
from typing import Callable, Optional

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

__all__ = ["rk4", "rk4_step", "rk4_steps", "dop853", "IntegrationFailed"]


def rk4(f: Callable, y, h):
    """One classical RK4 step of ``y' = f(y)`` of length `h`.

    Parameters
    ----------
    f : callable
        ``f(y) -> y'``, on CasADi symbols or NumPy arrays alike.
    y, h
        State and step (symbols or numbers).

    Returns
    -------
    The state after the step, of the type `f` returns.
    """
    k1 = f(y)
    k2 = f(y + h / 2 * k1)
    k3 = f(y + h / 2 * k2)
    k4 = f(y + h * k3)
    return y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def rk4_step(problem) -> ca.Function:
    """One RK4 step of the dynamics augmented with the Lagrange quadrature (MX; the
    multiple-shooting kernel's sub-step).

    Returns
    -------
    casadi.Function
        ``(x, u, p, dt) -> (x_next, q)`` where ``q`` approximates the integral
        of the Lagrange integrand over the step.
    """
    nx, nu, n_p = problem.nx, problem.nu, problem.n_p
    x, u, p, dt = ca.MX.sym("x", nx), ca.MX.sym("u", nu), ca.MX.sym("p", n_p), ca.MX.sym("dt")

    def rhs(state):
        return ca.vertcat(problem.dynamics(state[:nx], u, p), problem.lagrange(state[:nx], u, p))

    y_next = rk4(rhs, ca.vertcat(x, 0), dt)
    return ca.Function("rk4_step", [x, u, p, dt], [y_next[:nx], y_next[nx]],
                       ["x", "u", "p", "dt"], ["x_next", "q"])


_STEPS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def rk4_steps(problem, steps: int) -> ca.Function:
    """``(x0, U[nu, steps], H[1, steps], P[np, steps]) -> X[nx, steps]``: `steps` RK4 steps of
    the dynamics, each with its own control, length and parameters (one CasADi mapaccum of an SX
    step, cached per problem and count).

    Parameters
    ----------
    problem : OCP
    steps : int
    """
    cache = _STEPS.setdefault(problem, {})
    if steps not in cache:
        if "step" not in cache:
            x, u = ca.SX.sym("x", problem.nx), ca.SX.sym("u", problem.nu)
            h, p = ca.SX.sym("h"), ca.SX.sym("p", problem.n_p)
            cache["step"] = ca.Function("rk4_step", [x, u, h, p],
                                        [rk4(lambda y: problem.dynamics(y, u, p), x, h)])
        cache[steps] = cache["step"].mapaccum("rk4_steps", steps)
    return cache[steps]


class IntegrationFailed(Exception):
    """DOP853 stopped: a non-finite right-hand side, the evaluation budget spent, or its own
    failure; ``str()`` says which."""


def dop853(rhs: Callable[[float, np.ndarray], np.ndarray], x0, t0: float, t1: float,
           rtol: float, atol: float, budget: Optional[list] = None, dense: bool = False):
    """Integrate ``x' = rhs(t, x)`` from `t0` to `t1` with SciPy's DOP853.

    Parameters
    ----------
    rhs : callable
        ``rhs(t, x) -> (nx,)``.
    x0 : array_like, shape (nx,)
    t0, t1 : float
    rtol, atol : float
        DOP853's tolerances.
    budget : list of int, optional
        One element: right-hand-side evaluations left, shared between calls and decremented;
        when it runs out the integration stops (dynamics too fast or stiff for the tolerances
        would otherwise run for hours).
    dense : bool
        Keep the dense output (``result.sol``).

    Returns
    -------
    scipy.integrate.OdeResult
        ``y[:, -1]`` is the state at `t1`.

    Raises
    ------
    IntegrationFailed
        On a non-finite right-hand side (DOP853 would shrink its step forever on NaN), when the
        budget is spent, or when DOP853 fails.
    """
    def checked(t, x):
        if budget is not None:
            budget[0] -= 1
            if budget[0] < 0:
                raise IntegrationFailed(f"too many steps at t = {t:.6g}")
        dx = rhs(t, x)
        if not np.all(np.isfinite(dx)):
            raise IntegrationFailed(f"non-finite dynamics at t = {t:.6g}")
        return dx

    sim = solve_ivp(checked, (t0, t1), x0, method="DOP853", rtol=rtol, atol=atol, dense_output=dense)
    if sim.status != 0:
        raise IntegrationFailed(f"failed: {sim.message}")
    return sim
