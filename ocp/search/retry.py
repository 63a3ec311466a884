"""The retry policy: before a failure is reported, try a few changed setups.

A failed first attempt is retried with, in this order, each change applied to the FIRST
attempt's setup (not accumulated):

1. ``perturbed``: the guess with a smooth relative perturbation of 10 % (seeded);
2. ``horizon``: another final-time guess (free final time only): the middle of the bounds,
   the fitted estimate of :func:`ocp.guess.estimate_tf`, half or twice the first guess, the
   first of these more than 10 % away from it;
3. ``default guess``: the engine's own default guess (only when the caller gave one);
4. ``transcription``: the other transcription of :data:`ocp.transcriptions.registry.TRANSCRIPTIONS`.

It stops at the first success or when the budget (a number of extra attempts and, optionally,
seconds) is spent. Every attempt is recorded in ``Solution.attempts``; the returned solution
is the first success, or the first attempt's failure when none succeeds. A run stopped by
its own time limit is not retried.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Dict, List, Optional

import numpy as np

from ..guess import Guess, estimate_tf, linear_guess, perturb
from ..solution import Solution
from ..solvers.registry import SolverOptions
from ..transcriptions.registry import TRANSCRIPTIONS, Discretization, solve_single

__all__ = ["solve_with_retries", "RETRY_STEPS", "NOT_RETRIED"]

#: The changes tried after a failure, in order.
RETRY_STEPS = ("perturbed", "horizon", "default guess", "transcription")
#: Statuses that are not retried (the caller's own limit, or a success).
NOT_RETRIED = ("solved", "acceptable", "time_limit", "interrupted")


def _record(problem, index: int, change: str, method: str, tf_guess: float, sol: Solution,
            seconds: float) -> Dict[str, object]:
    tf_guess = float(np.clip(tf_guess, *problem.tf_bounds)) if problem.free_time else problem.tf
    return {"attempt": index, "change": change, "method": method, "tf_guess": float(tf_guess),
            "status": sol.status, "return_status": sol.return_status, "message": sol.message,
            "objective": sol.objective, "iterations": int(sol.stats.get("iterations", 0)),
            "seconds": float(seconds)}


def _other_horizon(problem, tf: float) -> Optional[float]:
    if not problem.free_time:
        return None
    lo, hi = problem.tf_bounds
    candidates = [0.5 * (lo + hi) if np.isfinite(hi) else None, estimate_tf(problem), 0.5 * tf, 2.0 * tf]
    for cand in candidates:
        if cand is None:
            continue
        cand = float(np.clip(cand, max(lo, 1e-9), hi))
        if abs(cand - tf) > 0.1 * tf:
            return cand
    return None


def _retimed(guess: Guess, tf: float) -> Guess:
    """The same trajectory shape stretched to horizon `tf` (warm-start data dropped)."""
    stretch = guess.tf / tf
    return Guess(lambda t: guess.state(np.atleast_1d(t) * stretch),
                 lambda t: guess.control(np.atleast_1d(t) * stretch), tf)


def _changes(problem, method: str, guess: Optional[Guess], base: Guess, seed: int):
    """Yield ``(change, method, guess)`` for each retry step that applies."""
    rng = np.random.default_rng(seed)
    yield "perturbed", method, perturb(base, rng, 0.1, problem.tf_bounds)   # a fixed tf stays
    tf = _other_horizon(problem, base.tf)
    if tf is not None:
        yield f"horizon tf = {tf:.6g}", method, _retimed(base, tf)
    if guess is not None:
        yield "default guess", method, linear_guess(problem)
    others = [name for name in TRANSCRIPTIONS if name != method]
    if others:
        yield f"transcription {others[0]}", others[0], base


def solve_with_retries(problem, mesh=50, guess: Optional[Guess] = None,
                       discretization: Discretization = Discretization(),
                       solver: SolverOptions = SolverOptions(), retries: int = 3, seed: int = 0,
                       retry_seconds: Optional[float] = None) -> Solution:
    """Solve once; on failure retry with the changes of :data:`RETRY_STEPS`.

    Parameters
    ----------
    problem : OCP
    mesh : Mesh or int
    guess : Guess, optional
        Guess of the first attempt (default: the engine's default guess).
    discretization : Discretization
        The first attempt's (its ``method`` the transcription).
    solver : SolverOptions
    retries : int
        At most this many extra attempts (0: a single solve, recorded as one attempt).
    seed : int
        Seed of the perturbed guess.
    retry_seconds : float, optional
        No new attempt starts once this much wall time has been spent in all.

    Returns
    -------
    Solution
        The first successful attempt, else the first attempt; ``attempts`` lists them all.
    """
    if int(retries) != retries or retries < 0:
        raise ValueError(f"retries must be a non-negative integer, got {retries}")
    start = time.perf_counter()
    base = guess if guess is not None else linear_guess(problem)
    tic = time.perf_counter()
    method = discretization.method
    first = solve_single(problem, mesh, guess, discretization, solver)
    attempts: List[Dict[str, object]] = [
        _record(problem, 1, "as given" if guess is not None else "default guess", method, base.tf, first,
                time.perf_counter() - tic)]
    result = first
    if first.status not in NOT_RETRIED:
        for change, how, trial in _changes(problem, method, guess, base, seed):
            if len(attempts) > retries:
                break
            if retry_seconds is not None and time.perf_counter() - start >= retry_seconds:
                break
            tic = time.perf_counter()
            sol = solve_single(problem, mesh, trial, replace(discretization, method=how), solver)
            attempts.append(_record(problem, len(attempts) + 1, change, how, trial.tf, sol, time.perf_counter() - tic))
            if sol.success:
                result = sol
                break
    result.attempts = attempts
    return result
