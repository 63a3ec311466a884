"""The retry policy (:class:`Retry`): before a failure is reported, try a few changed setups.

A failed first attempt is retried with, in this order (:attr:`Retry.steps`), each change applied
to the FIRST attempt's setup (not accumulated):

1. ``perturbed``: the guess with a smooth relative perturbation of 10 % (seeded);
2. ``horizon``: another final-time guess (free final time only): the middle of the bounds,
   the fitted estimate of :func:`ocp.guess.estimate_tf`, half or twice the first guess, the
   first of these more than 10 % away from it;
3. ``default guess``: the engine's own default guess (only when the caller gave one);
4. ``transcription``: the other transcription of :data:`ocp.transcriptions.registry.TRANSCRIPTIONS`.

It stops at the first success or when the budget (:attr:`Retry.count` extra attempts and,
optionally, :attr:`Retry.seconds`) is spent. A fallback is this policy, never a solve calling
itself. Every attempt is recorded in ``Solution.attempts``; the returned solution
is the first success, or the first attempt's failure when none succeeds. A run stopped by
its own time limit is not retried.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Dict, List, Optional, Tuple

import numpy as np

from .. import fields
from ..guess import Guess, estimate_tf, linear_guess, perturb
from ..solution import Solution
from ..solvers.registry import SolverOptions
from ..transcriptions.registry import TRANSCRIPTIONS, Discretization, solve_single

__all__ = ["Retry", "RETRY_STEPS", "NOT_RETRIED"]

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


def _changes(problem, steps, method: str, guess: Optional[Guess], base: Guess, seed: int):
    """Yield ``(change, method, guess)`` for each of `steps` that applies, in their order."""
    rng = np.random.default_rng(seed)
    for step in steps:
        if step == "perturbed":
            yield "perturbed", method, perturb(base, rng, 0.1, problem.tf_bounds)   # a fixed tf stays
        elif step == "horizon":
            tf = _other_horizon(problem, base.tf)
            if tf is not None:
                yield f"horizon tf = {tf:.6g}", method, _retimed(base, tf)
        elif step == "default guess":
            if guess is not None:
                yield "default guess", method, linear_guess(problem)
        elif step == "transcription":
            others = [name for name in TRANSCRIPTIONS if name != method]
            if others:
                yield f"transcription {others[0]}", others[0], base


@dataclass(frozen=True)
class Retry:
    """The retry policy of a single solve (see the module docstring), checked when made.

    Attributes
    ----------
    steps : tuple of str
        The changes tried after a failure, in this order: any of :data:`RETRY_STEPS`, each
        at most once (default all, in their order).
    count : int
        At most this many extra attempts (0: a single solve, recorded as one attempt).
    seconds : float, optional
        No new attempt starts once this much wall time has been spent in all (None: no limit).
    """

    steps: Tuple[str, ...] = RETRY_STEPS
    count: int = 3
    seconds: Optional[float] = None

    def __post_init__(self):
        steps = tuple(self.steps) if isinstance(self.steps, (list, tuple)) else None
        if steps is None or len(set(steps)) != len(steps) or not set(steps) <= set(RETRY_STEPS):
            raise ValueError(f"Retry.steps must be distinct steps of {RETRY_STEPS}, got {self.steps!r}")
        object.__setattr__(self, "steps", steps)
        object.__setattr__(self, "count", fields.integer(self, "count", 0))
        object.__setattr__(self, "seconds", fields.positive_or_none(self, "seconds"))

    def solve(self, problem, mesh=50, guess: Optional[Guess] = None,
              discretization: Discretization = Discretization(),
              solver: SolverOptions = SolverOptions(), seed: int = 0) -> Solution:
        """Solve once; on failure retry with the changes of :attr:`steps`.

        Parameters
        ----------
        problem : OCP
        mesh : Mesh or int
        guess : Guess, optional
            Guess of the first attempt (default: the engine's default guess).
        discretization : Discretization
            The first attempt's (its ``method`` the transcription).
        solver : SolverOptions
        seed : int
            Seed of the perturbed guess.

        Returns
        -------
        Solution
            The first successful attempt, else the first attempt; ``attempts`` lists them all.
        """
        start = time.perf_counter()
        base = guess if guess is not None else linear_guess(problem)
        method = discretization.method
        tic = time.perf_counter()
        first = solve_single(problem, mesh, guess, discretization, solver)
        attempts: List[Dict[str, object]] = [
            _record(problem, 1, "as given" if guess is not None else "default guess", method, base.tf,
                    first, time.perf_counter() - tic)]
        result = first
        if first.status not in NOT_RETRIED:
            for change, how, trial in _changes(problem, self.steps, method, guess, base, seed):
                if len(attempts) > self.count:
                    break
                if self.seconds is not None and time.perf_counter() - start >= self.seconds:
                    break
                tic = time.perf_counter()
                sol = solve_single(problem, mesh, trial, replace(discretization, method=how), solver)
                attempts.append(_record(problem, len(attempts) + 1, change, how, trial.tf, sol,
                                        time.perf_counter() - tic))
                if sol.success:
                    result = sol
                    break
        result.attempts = attempts
        return result
