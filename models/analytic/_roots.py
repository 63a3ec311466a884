"""Vectorized inversion of monotone functions (safeguarded Newton inside a bracket)."""
from __future__ import annotations

import math

import numpy as np


def invert_increasing(f, fprime, target, lo, hi, guess=None, xtol: float = 4e-16,
                      maxiter: int = 200):
    """Solve f(x) = target for x in [lo, hi], f increasing, elementwise.

    Newton steps that leave the current bracket are replaced by bisection, so the iteration
    converges for any increasing f (fprime may vanish at a bracket end).

    Parameters
    ----------
    f, fprime : callable
        Vectorized function and its derivative.
    target, lo, hi : array_like
        Broadcast together; f(lo) <= target <= f(hi) is assumed.
    guess : array_like, optional
        Starting point (default: the bracket midpoint).
    xtol : float
        Relative step size at which to stop.

    Returns
    -------
    ndarray
    """
    target, lo, hi = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (target, lo, hi)))
    if target.size == 1:            # the per-step call of an ODE right-hand side: plain floats
        g0 = None if guess is None else float(np.ravel(guess)[0])
        x = _invert_scalar(f, fprime, float(target.ravel()[0]), float(lo.ravel()[0]),
                           float(hi.ravel()[0]), g0, xtol, maxiter)
        return np.full(target.shape, x)
    lo, hi = lo.copy(), hi.copy()
    x = 0.5 * (lo + hi) if guess is None else np.clip(np.broadcast_to(guess, lo.shape), lo, hi).astype(float)
    for _ in range(maxiter):
        g = f(x) - target
        lo = np.where(g <= 0.0, x, lo)
        hi = np.where(g >= 0.0, x, hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_new = x - g / fprime(x)
        outside = ~np.isfinite(x_new) | (x_new <= lo) | (x_new >= hi)
        x_new = np.where(outside, 0.5 * (lo + hi), x_new)
        x_new = np.where(g == 0.0, x, x_new)
        done = np.abs(x_new - x) <= xtol * np.maximum(1.0, np.abs(x))
        done |= (hi - lo) <= xtol * np.maximum(1.0, np.abs(x))
        x = x_new
        if np.all(done):
            break
    return x


def _invert_scalar(f, fprime, target, lo, hi, guess, xtol, maxiter):
    x = 0.5 * (lo + hi) if guess is None else min(max(guess, lo), hi)
    for _ in range(maxiter):
        g = float(f(x)) - target
        if g == 0.0:
            return x
        if g < 0.0:
            lo = x
        else:
            hi = x
        d = float(fprime(x))
        x_new = x - g / d if d != 0.0 else math.nan
        if not (lo < x_new < hi):
            x_new = 0.5 * (lo + hi)
        scale = xtol * max(1.0, abs(x))
        if abs(x_new - x) <= scale or hi - lo <= scale:
            return x_new
        x = x_new
    return x
