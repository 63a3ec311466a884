"""The one-call entry point :func:`solve`."""

from __future__ import annotations

from typing import Optional, Sequence

from .guess import Guess
from .search.multistart import multistart
from .search.refine import refine as refine_solve
from .search.retry import solve_with_retries
from .solution import Solution

__all__ = ["solve"]


def solve(problem, method: str = "multiple-shooting", intervals=50, degree: int = 3,
          scheme: str = "legendre", controls: str = "constant", guess: Optional[Guess] = None,
          ipopt: Optional[dict] = None,
          refine: bool = False, starts: int = 1, seed: int = 0,
          max_seconds: Optional[float] = None, *, substeps: int = 1, check_points: int = 0,
          methods: Optional[Sequence[str]] = None, tol: float = 1e-6, max_passes: int = 5,
          expand: bool = True, verbose: bool = False, verify: bool = True,
          derivatives: str = "structured", compile: Optional[bool] = None,
          threads: int = 1, refine_switches: Optional[float] = None, nlp: str = "ipopt",
          fatrop: Optional[dict] = None, retries: int = 3, scaling: bool = False,
          retry_seconds: Optional[float] = None) -> Solution:
    """Transcribe and solve an OCP.

    Parameters
    ----------
    problem : OCP
    method : {"multiple-shooting", "collocation"}
    intervals : int or Mesh
        Number of uniform intervals, or a (non-uniform) mesh.
    degree, scheme
        Collocation degree (1..9) and points ("legendre" or "radau").
    controls : {"constant", "polynomial", "continuous"}
        Collocation controls: one value per interval, or a polynomial of degree d-1 through
        values at the collocation points, discontinuous or continuous at the nodes (see
        :class:`~ocp.transcriptions.collocation.DirectCollocation`).
        Multiple shooting ignores it.
    guess : Guess, optional
        Initial guess (default linear between boundary states).
    ipopt : dict, optional
        IPOPT options passed through.
    refine : bool
        Refine the mesh until the relative interval defect is below `tol`
        (at most `max_passes` solves).
    starts : int
        Number of multistart initial guesses (seeded by `seed`); with
        `methods` several transcriptions are tried.
    seed : int
    max_seconds : float, optional
        Wall-time limit of each IPOPT run.
    substeps : int
        RK4 steps per interval for multiple shooting.
    check_points : int
        Path constraints also at this many points inside each interval (RK sub-step states
        for shooting, points of the state polynomial for collocation; default 0).
    methods : sequence of str, optional
        Transcriptions for multistart (default ``[method]``).
    tol, max_passes
        Refinement settings.
    refine_switches : float, optional
        Also halve the intervals around control switches (jumps above this fraction of the
        bound range) at every pass; implies `refine` (see :func:`ocp.search.refine.refine`).
    expand : bool
        Expand the interval kernel to SX.
    verbose : bool
        Let IPOPT print.
    verify : bool
        Re-simulate the solution (forced on when refining).
    derivatives, compile, threads
        How derivatives are formed and evaluated (see
        :class:`~ocp.transcriptions.base.Transcription`).
    nlp : {"ipopt", "fatrop"}
        The NLP solver (see :meth:`ocp.transcriptions.base.Transcription.solve`); `fatrop` holds
        fatrop's own options.
    scaling : bool
        Scale variables and defect rows automatically (:mod:`ocp.derivatives.scaling`; IPOPT only).
    retries : int
        A single solve (no multistart, no refinement) that fails is retried at most this many
        times with a perturbed guess, another horizon, the default guess, the other
        transcription (:mod:`ocp.search.retry`); 0 turns the policy off. Every attempt is in
        ``Solution.attempts``.
    retry_seconds : float, optional
        Wall-time budget of all attempts together (no new attempt starts after it).

    Returns
    -------
    Solution
        A failed solve is reported through ``Solution.status``, not raised.
    """
    options = dict(degree=degree, scheme=scheme, controls=controls, substeps=substeps,
                   check_points=check_points, expand=expand, ipopt=ipopt,
                   verbose=verbose, max_seconds=max_seconds, verify=verify,
                   derivatives=derivatives, compile=compile, threads=threads, nlp=nlp,
                   fatrop=fatrop, scaling=scaling)
    if starts > 1 or (methods is not None and len(methods) > 1):
        return multistart(problem, starts, seed, methods or (method,), intervals, guess,
                          refine=refine, tol=tol, max_passes=max_passes,
                          switches=refine_switches, **options)
    if refine or refine_switches is not None:
        return refine_solve(problem, method, intervals, guess, tol, max_passes,
                            switches=refine_switches, **options)
    return solve_with_retries(problem, method, intervals, guess, retries=retries, seed=seed,
                              retry_seconds=retry_seconds, **options)
