"""The one-call entry point :func:`solve`."""

from __future__ import annotations

from typing import Optional, Sequence

from .guess import Guess
from .options import Discretization, SolverOptions, from_keywords
from .search.multistart import multistart
from .search.refine import refine as refine_solve
from .search.retry import Retry
from .solution import Solution

__all__ = ["solve"]


def solve(problem, intervals=50, guess: Optional[Guess] = None, *, refine: bool = False,
          starts: int = 1, seed: int = 0, methods: Optional[Sequence[str]] = None,
          tol: float = 1e-6, max_passes: int = 5, refine_switches: Optional[float] = None,
          retry: Retry = Retry(), discretization: Optional[Discretization] = None,
          solver: Optional[SolverOptions] = None, **options) -> Solution:
    """Transcribe and solve an OCP.

    Parameters
    ----------
    problem : OCP
    intervals : int or Mesh
        Number of uniform intervals, or a (non-uniform) mesh.
    guess : Guess, optional
        Initial guess (default linear between boundary states).
    refine : bool
        Refine the mesh until the relative interval defect is below `tol`
        (at most `max_passes` solves).
    starts : int
        Number of multistart initial guesses (seeded by `seed`); with
        `methods` several transcriptions are tried.
    seed : int
    methods : sequence of str, optional
        Transcriptions for multistart (default the discretization's ``method``).
    tol, max_passes
        Refinement settings.
    refine_switches : float, optional
        Also halve the intervals around control switches (jumps above this fraction of the
        bound range) at every pass; implies `refine` (see :func:`ocp.search.refine.refine`).
    retry : Retry
        A single solve (no multistart, no refinement) that fails is retried by this policy
        (:class:`ocp.search.retry.Retry`: at most ``count`` = 3 more attempts, with a perturbed
        guess, another horizon, the default guess, the other transcription, within ``seconds``);
        ``Retry(count=0)`` turns it off. Every attempt is in ``Solution.attempts``.
    discretization : Discretization, optional
        How the OCP becomes an NLP (default: :class:`~ocp.options.Discretization`'s defaults).
    solver : SolverOptions, optional
        How the NLP is solved (default: :class:`~ocp.options.SolverOptions`'s defaults).
    **options
        Fields of :class:`~ocp.options.Discretization` (``method``, ``degree``, ``scheme``,
        ``controls``, ``substeps``, ``check_points``, ``expand``, ``derivatives``,
        ``compile``, ``threads``) and of :class:`~ocp.options.SolverOptions` (``nlp``,
        ``ipopt``, ``fatrop``, ``verbose``, ``max_seconds``, ``scaling``, ``verify``,
        ``fatrop_derivatives``) by name, over `discretization` and `solver`
        (:func:`ocp.options.from_keywords`). Any other keyword is a TypeError.

    Returns
    -------
    Solution
        A failed solve is reported through ``Solution.status``, not raised.

    Examples
    --------
    ``solve(problem, intervals=20, method="collocation", degree=3)`` is
    ``solve(problem, intervals=20, discretization=Discretization(method="collocation", degree=3))``.
    """
    discretization, solver = from_keywords(options, discretization, solver)
    if starts > 1 or (methods is not None and len(methods) > 1):
        return multistart(problem, starts, seed, methods, intervals, guess, refine=refine, tol=tol,
                          max_passes=max_passes, switches=refine_switches,
                          discretization=discretization, solver=solver)
    if refine or refine_switches is not None:
        return refine_solve(problem, intervals, guess, discretization, solver, tol, max_passes,
                            switches=refine_switches)
    return retry.solve(problem, intervals, guess, discretization, solver, seed=seed)
