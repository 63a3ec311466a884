"""Globalization: solve from several seeded initial guesses, keep the best."""

from __future__ import annotations

from dataclasses import replace
from typing import Callable, Optional, Sequence

import numpy as np

from ..guess import Guess, linear_guess, perturb
from ..solution import Solution
from ..solvers.registry import SolverOptions
from ..transcriptions.registry import Discretization, solve_single
from .refine import refine as refine_solve

__all__ = ["multistart"]


def multistart(problem, starts: int = 4, seed: int = 0, methods: Optional[Sequence[str]] = None,
               mesh=50, guess: Optional[Guess] = None,
               builders: Sequence[Callable[[object, np.random.Generator], Guess]] = (),
               scale: float = 0.2, refine: bool = False, tol: float = 1e-6, max_passes: int = 5,
               switches: Optional[float] = None,
               progress: Optional[Callable[[int, int, float], None]] = None,
               discretization: Discretization = Discretization(),
               solver: SolverOptions = SolverOptions()) -> Solution:
    """Solve from `starts` initial guesses for every method; return the best success.

    Guesses, in order: the base guess (`guess` or the linear guess), one per
    builder ``builder(problem, rng) -> Guess``, then random perturbations of
    the base guess (:func:`ocp.guess.perturb`), truncated to `starts`. All
    randomness comes from ``numpy.random.default_rng(seed)``.

    Parameters
    ----------
    problem : OCP
    starts : int
        Number of initial guesses (each solved with every method).
    seed : int
    methods : sequence of str, optional
        Transcriptions to run, e.g. both registered ones (default: ``discretization.method``);
        each run is `discretization` with its method.
    mesh : Mesh or int
    guess : Guess, optional
    builders : sequence of callables
    scale : float
        Relative size of the random perturbations.
    refine, tol, max_passes, switches
        Refine each start (see :func:`ocp.search.refine.refine`); `switches` implies `refine`.
    progress : callable, optional
        ``progress(done, total, best)`` after every run: runs finished, runs planned and the
        best successful objective so far (NaN before the first success). The caller draws it.
    discretization : Discretization
    solver : SolverOptions

    Returns
    -------
    Solution
        The successful solution with the lowest objective (the first run if
        none succeeded), with ``multistart``: ``starts`` (runs made),
        ``objectives``, ``statuses``, ``methods``, ``best`` (index) and
        ``spread`` ``{"min", "max", "relative"}`` over successful runs.
    """
    if starts < 1:
        raise ValueError(f"starts must be >= 1, got {starts}")
    methods = (discretization.method,) if methods is None else tuple(methods)
    by_method = {method: replace(discretization, method=method) for method in methods}
    rng = np.random.default_rng(seed)
    base = linear_guess(problem) if guess is None else guess
    # builders beyond the number of starts are never called (a builder may simulate)
    guesses = [base] + [build(problem, rng) for build in builders[:max(starts - 1, 0)]]
    while len(guesses) < starts:
        guesses.append(perturb(base, rng, scale, problem.tf_bounds))
    guesses = guesses[:starts]
    runs, used = [], []
    total, best_so_far = len(guesses) * len(methods), float("nan")
    for start in guesses:
        for method in methods:
            if refine or switches is not None:       # switch refinement implies refinement
                runs.append(refine_solve(problem, mesh, start, by_method[method], solver, tol,
                                         max_passes, switches=switches))
            else:
                runs.append(solve_single(problem, mesh, start, by_method[method], solver))
            used.append(method)
            if runs[-1].success and np.isfinite(runs[-1].objective):
                best_so_far = float(np.fmin(best_so_far, runs[-1].objective))
            if progress is not None:
                progress(len(runs), total, best_so_far)
    good = [i for i, s in enumerate(runs) if s.success and np.isfinite(s.objective)]
    best = min(good, key=lambda i: runs[i].objective) if good else 0
    values = np.array([runs[i].objective for i in good])
    low, high = (float(values.min()), float(values.max())) if good else (np.nan, np.nan)
    runs[best].multistart = {
        "starts": len(runs),
        "objectives": [float(s.objective) for s in runs],
        "statuses": [s.status for s in runs],
        "methods": used,
        "best": best,
        "spread": {"min": low, "max": high,
                   "relative": (high - low) / max(1.0, abs(low)) if good else np.nan},
    }
    return runs[best]
