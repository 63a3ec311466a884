"""Initial guesses: trajectories as functions of time, independent of the grid.

A :class:`Guess` holds ``state(t)`` and ``control(t)`` callables and a final
time; a transcription samples them on its own nodes and collocation points.
A guess built from a previous :class:`~ocp.solution.Solution` also carries the
raw decision vector and multipliers, used as an IPOPT warm start when the new
transcription has the same grid.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, Optional

import casadi as ca
import numpy as np
from .integrators import IntegrationFailed, dop853, rk4, rk4_steps
from .numeric import numeric

__all__ = ["Guess", "linear_guess", "simulate_guess", "from_solution", "perturb",
           "interior_control", "default_control", "estimate_tf", "target_miss"]


@dataclass(frozen=True, eq=False)
class Guess:
    """An initial guess of a trajectory.

    Parameters
    ----------
    state : callable
        ``state(t) -> (len(t), nx)`` for a 1-D array of times.
    control : callable
        ``control(t) -> (len(t), nu)``.
    tf : float
        Final time of the guess.
    w, lam_x, lam_g : ndarray, optional
        Primal point and multipliers of a previous solve (warm start).
    signature : tuple, optional
        Grid signature of the transcription `w` belongs to.
    """

    state: Callable[[np.ndarray], np.ndarray]
    control: Callable[[np.ndarray], np.ndarray]
    tf: float
    w: Optional[np.ndarray] = None
    lam_x: Optional[np.ndarray] = None
    lam_g: Optional[np.ndarray] = None
    signature: Optional[tuple] = None


def _pick(lo, hi, fallback):
    """`fallback` clipped into [lo, hi] (the fixed value where lo == hi)."""
    return np.clip(np.broadcast_to(np.asarray(fallback, dtype=float), lo.shape), lo, hi)


def _boundary_states(problem):
    """Guesses of x(0) and x(tf) from the (intersected) boundary bounds."""
    x0 = _pick(*problem.x0_bounds(), 0.0)
    xf = _pick(*problem.xf_bounds(), x0)
    x0 = _pick(*problem.x0_bounds(), xf)  # components only bounded at the end follow xf
    return x0, xf


#: Where the default control sits in its bounds: off the middle, so that a control entering
#: through an even or odd function (cos u, sin u, u^2, |u| ...) of symmetric bounds does not
#: start at the stationary point where some of its derivatives vanish. Which side (55 % or
#: 45 % of the range) is chosen by :func:`default_control` from where the dynamics go.
INTERIOR_FRACTION = 0.55


def interior_control(lo, hi, fraction: float = INTERIOR_FRACTION) -> np.ndarray:
    """A non-zero value strictly inside each control's bounds (a default control guess).

    Finite bounds: ``lo + fraction (hi - lo)`` (``1 - fraction`` if that is zero); one finite
    bound: ``0.1 max(1, |bound|)`` inside it; unbounded: 0.1; equal bounds: their value.

    Parameters
    ----------
    lo, hi : ndarray, shape (nu,)
    fraction : float
        Position in the range of finite bounds (default 0.55).

    Returns
    -------
    ndarray, shape (nu,)
    """
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    with np.errstate(invalid="ignore"):      # inf - inf in the branches not taken
        return _interior(lo, hi, float(fraction))


def _interior(lo, hi, fraction):
    u = np.full(lo.shape, 0.1)
    both = np.isfinite(lo) & np.isfinite(hi)
    width = np.where(both, hi - lo, 0.0)
    mid = lo + fraction * width
    mid = np.where(np.abs(mid) < 1e-3 * width, lo + (1 - fraction) * width, mid)
    u = np.where(both, mid, u)
    only_lo, only_hi = np.isfinite(lo) & ~np.isfinite(hi), ~np.isfinite(lo) & np.isfinite(hi)
    u = np.where(only_lo, lo + 0.1 * np.maximum(1.0, np.abs(lo)), u)
    u = np.where(only_hi, hi - 0.1 * np.maximum(1.0, np.abs(hi)), u)
    return np.where(lo == hi, lo, u)


def _horizon(problem) -> float:
    """The horizon :func:`target_miss` simulates: the fixed tf, else the middle of finite tf
    bounds, else tf_guess. Not an estimate, which itself needs the default control, and not
    the stored tf_guess when the bounds are finite, which is that estimate once the problem is
    built: the default control must be the same before and after."""
    if not problem.free_time:
        return problem.tf
    lo, hi = problem.tf_bounds
    return 0.5 * (lo + hi) if np.isfinite(hi) else float(problem.tf_guess)


def target_miss(problem, u, steps: int = 32) -> float:
    """How far the constant control `u` takes the state from the target: the scaled distance
    of ``x(T)`` to the box of final bounds, ``x`` simulated from the guessed ``x(0)`` over the
    guessed horizon (RK4, `steps` steps). inf when the simulation is not finite; 0 when no
    final state is bounded.

    Parameters
    ----------
    problem : OCP
    u : array_like, shape (nu,)
    steps : int
    """
    (x0, _), (lo, hi) = _boundary_states(problem), problem.xf_bounds()
    f, p, u = numeric(problem.dynamics), problem.p, np.asarray(u, dtype=float)
    h, x = _horizon(problem) / steps, x0.copy()
    with np.errstate(all="ignore"):
        for _ in range(steps):
            x = rk4(lambda y: f(y, u, p), x, h)
            if not np.all(np.isfinite(x)):
                return float("inf")
        finite = np.concatenate([x0, lo[np.isfinite(lo)], hi[np.isfinite(hi)]])
        scale = max(1.0, float(np.abs(finite).max(initial=0.0)))
        miss = (np.maximum(lo - x, 0.0) + np.maximum(x - hi, 0.0)) / scale
    return float(np.linalg.norm(miss))


def _vanishing_derivatives(problem, u, samples) -> int:
    """How many structural nonzeros of d(f, L, g)/du vanish at control `u` along the line."""
    xs, us = ca.MX.sym("x", problem.nx), ca.MX.sym("u", problem.nu)
    ps = ca.MX.sym("p", problem.n_p)
    out = ca.vertcat(problem.dynamics(xs, us, ps), problem.lagrange(xs, us, ps),
                     problem.path(xs, us, ps))
    jac = ca.Function("jac_u", [xs, us, ps], [ca.jacobian(out, us)])
    count = 0
    for x in samples:
        values = np.asarray(jac(x, u, problem.p).nonzeros(), dtype=float)
        count += int(np.count_nonzero(np.abs(values) <= 1e-12 * max(1.0, np.abs(values).max(initial=0))))
    return count


def default_control(problem) -> np.ndarray:
    """The engine's default constant control: 0 (clipped into the bounds), unless that is a
    degenerate point, then an interior value on the side that heads for the target.

    Degenerate means: more structural nonzeros of ``d(dynamics, lagrange, path)/du`` vanish
    there (along the straight-line guess) than at the interior value, e.g. ``sin u`` or ``u^2``
    at ``u = 0``. Such a point gives IPOPT a KKT matrix with numerically zero entries in its
    pattern (a control that, to first order, does not act). A control-affine model, whose
    ``df/du`` does not depend on u, keeps the zero control.

    The interior value is :func:`interior_control` at 55 % or at 45 % of the bound range,
    whichever has the smaller :func:`target_miss` (55 % on a tie): the two sides of the middle
    can act in opposite directions (``cos u`` on ``[0, pi]``), and a start whose control drives
    the state away from the target can lead the solver to another local optimum.
    """
    zero = _pick(problem.u_lb, problem.u_ub, 0.0)
    sides = [interior_control(problem.u_lb, problem.u_ub, fraction)
             for fraction in (INTERIOR_FRACTION, 1.0 - INTERIOR_FRACTION)]
    if problem.nu == 0 or np.array_equal(zero, sides[0]):
        return zero
    x0, xf = _boundary_states(problem)
    samples = [x0 + s * (xf - x0) for s in (0.25, 0.5, 0.75)]
    interior = sides[0]
    if not np.array_equal(sides[0], sides[1]):
        misses = [target_miss(problem, side) for side in sides]
        interior = sides[int(misses[1] < misses[0])]
    if _vanishing_derivatives(problem, zero, samples) > _vanishing_derivatives(problem, interior, samples):
        return interior
    return zero


def _constant_control(problem):
    return default_control(problem)


def estimate_tf(problem, samples: int = 9) -> Optional[float]:
    """A cheap guess of a free final time: the one that best fits the default guess.

    Along the straight line ``x(s) = x0 + s (xf - x0)`` under the default control, the time
    ``T`` that makes ``dx/dt = (xf - x0) / T`` closest (least squares over `samples` points) to
    the dynamics ``f(x(s), u)`` is ``1/T = sum_k (xf - x0) . f_k / (K |xf - x0|^2)``, clipped
    into the bounds. Returns None when the line has no length or the fit does not give a
    positive finite time (the caller then takes the middle of the bounds).

    Parameters
    ----------
    problem : OCP
    samples : int
        Points of the line where the dynamics are evaluated.
    """
    x0, xf = _boundary_states(problem)
    dx = xf - x0
    length2 = float(dx @ dx)
    if not np.isfinite(length2) or length2 == 0.0:
        return None
    f, u, p = numeric(problem.dynamics), _constant_control(problem), problem.p
    s = (np.arange(samples) + 0.5) / samples
    rates = np.array([f(x0 + si * dx, u, p) for si in s])
    if not np.all(np.isfinite(rates)):
        return None
    inverse = float(np.mean(rates @ dx)) / length2
    if not np.isfinite(inverse) or inverse <= 0.0:
        return None
    lo, hi = problem.tf_bounds
    return float(np.clip(1.0 / inverse, max(lo, 1e-3 * hi if np.isfinite(hi) else lo), hi))


def _as_times(t):
    return np.atleast_1d(np.asarray(t, dtype=float))


def linear_guess(problem, tf: Optional[float] = None, u=None) -> Guess:
    """Straight line between boundary states, constant control.

    Parameters
    ----------
    problem : OCP
        The problem; x(0) and x(tf) come from the bounds where fixed (or from a
        finite bound, else 0), clipped to the state bounds.
    tf : float, optional
        Final time (default: the fixed tf or ``problem.tf_guess``).
    u : array_like, optional
        Constant control (default: :func:`default_control`: 0 clipped into the bounds, or a
        non-zero interior value where 0 is a degenerate point).

    Returns
    -------
    Guess
    """
    tf = float(problem.tf_initial if tf is None else tf)
    x0, xf = _boundary_states(problem)
    u = _constant_control(problem) if u is None else np.asarray(u, dtype=float).ravel()

    def state(t):
        s = np.clip(_as_times(t) / tf, 0.0, 1.0)[:, None]
        return (1 - s) * x0 + s * xf

    def control(t):
        return np.tile(u, (_as_times(t).size, 1))

    return Guess(state, control, tf)


def _fixed_step(problem, control, tf: float, x0: np.ndarray, steps: int):
    """States at ``linspace(0, tf, steps + 1)`` under `control` sampled at the step midpoints."""
    tk = np.linspace(0.0, tf, steps + 1)
    h = tf / steps
    U = np.column_stack([np.asarray(control(t + h / 2), dtype=float).ravel() for t in tk[:-1]])
    P = np.tile(np.asarray(problem.p, float).reshape(-1, 1), (1, steps))
    X = np.asarray(rk4_steps(problem, steps)(x0, U, np.full((1, steps), h), P))
    X = np.column_stack([x0, X]).T
    if not np.all(np.isfinite(X)):
        raise ValueError("simulation of the control guess: non-finite states")
    return tk, X


def simulate_guess(problem, control: Callable[[float], np.ndarray], tf: Optional[float] = None,
                   x0=None, rtol: float = 1e-8, atol: float = 1e-10,
                   steps: Optional[int] = None) -> Guess:
    """Integrate the dynamics forward under a given control function u(t).

    Parameters
    ----------
    problem : OCP
    control : callable
        ``control(t) -> (nu,)`` at a scalar time, e.g. a periodic gait.
    tf : float, optional
        Horizon (default: the fixed tf or ``problem.tf_guess``).
    x0 : array_like, optional
        Initial state (default: from the initial bounds, as in :func:`linear_guess`).
    rtol, atol : float
        Tolerances of the scipy integrator.
    steps : int, optional
        Instead of the adaptive integrator, `steps` fixed RK4 steps with the control sampled
        at each step's midpoint and the state linear between steps: a start, not a reference
        (one CasADi call; a gait with hundreds of switches costs DOP853 seconds, since it
        shortens its step at every switch).

    Returns
    -------
    Guess
        Dense state of the simulation; the control function itself.
    """
    tf = float(problem.tf_initial if tf is None else tf)
    x0 = _boundary_states(problem)[0] if x0 is None else np.asarray(x0, dtype=float).ravel()

    def control_array(t):
        return np.array([np.asarray(control(ti), dtype=float).ravel() for ti in _as_times(t)])

    if steps is not None:
        tk, X = _fixed_step(problem, control, tf, x0, int(steps))

        def fixed_state(t):
            tq = np.clip(_as_times(t), 0.0, tf)
            return np.column_stack([np.interp(tq, tk, X[:, i]) for i in range(X.shape[1])])
        return Guess(fixed_state, control_array, tf)

    f, p = numeric(problem.dynamics), problem.p
    try:
        sim = dop853(lambda t, x: f(x, control(t), p), x0, 0.0, tf, rtol, atol, dense=True)
    except IntegrationFailed as err:
        raise ValueError(f"simulation of the control guess: {err}") from None

    def state(t):
        return sim.sol(np.clip(_as_times(t), 0.0, tf)).T

    return Guess(state, control_array, tf)


def from_solution(solution, multipliers: bool = True) -> Guess:
    """Warm-start guess from a previous Solution (dense state, ZOH control, multipliers).

    Parameters
    ----------
    solution : Solution
    multipliers : bool
        Keep the multipliers (an IPOPT warm start, :data:`ocp.solvers.ipopt.WARM_START`, when
        the grid is the same), also for continuation in a parameter: on the 21-point Gamma
        sweep of transfer-circle the neighbour's primal-dual point takes 23.6 iterations per
        point (``python benchmarks/fatrop_split.py --intervals --sweep 21``); False: IPOPT
        starts its barrier afresh from the primal point.
    """
    lam_x, lam_g = (solution.lam_x, solution.lam_g) if multipliers else (None, None)
    return Guess(solution.state, solution.control, float(solution.tf), solution.w,
                 lam_x, lam_g, solution.signature)


def perturb(guess: Guess, rng: np.random.Generator, scale: float = 0.1, tf_bounds=None,
            knots: int = 9) -> Guess:
    """Random smooth perturbation of a guess (for multistart).

    States and controls get relative noise interpolated between `knots` random
    values over the horizon; tf is multiplied by ``exp(scale * N(0, 1))``.
    The warm-start data are dropped.

    Parameters
    ----------
    guess : Guess
    rng : numpy.random.Generator
    scale : float
        Relative size of the perturbation.
    tf_bounds : (float, float), optional
        Bounds the perturbed tf is clipped to.
    knots : int
        Number of random knots in time.
    """
    tk = np.linspace(0.0, guess.tf, knots)
    xs, us = guess.state(tk), guess.control(tk)
    x_noise = rng.standard_normal(xs.shape) * scale * np.maximum(1.0, np.abs(xs).max(axis=0))
    u_noise = rng.standard_normal(us.shape) * scale * np.maximum(1.0, np.abs(us).max(axis=0))
    tf = guess.tf * float(np.exp(scale * rng.standard_normal()))
    if tf_bounds is not None:
        tf = float(np.clip(tf, *tf_bounds))
    stretch = guess.tf / tf

    def interp(t, noise):
        return np.stack([np.interp(t, tk, noise[:, i]) for i in range(noise.shape[1])], axis=1)

    def state(t):
        t = _as_times(t) * stretch
        return guess.state(t) + interp(t, x_noise)

    def control(t):
        t = _as_times(t) * stretch
        return guess.control(t) + interp(t, u_noise)

    return replace(guess, state=state, control=control, tf=tf, w=None, lam_x=None,
                   lam_g=None, signature=None)
