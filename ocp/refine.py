"""Mesh refinement driven by the independent re-simulation defect."""

from __future__ import annotations

from typing import Optional

import numpy as np

from .guess import Guess, from_solution
from .mesh import Mesh
from .registry import solve_single
from .solution import Solution

__all__ = ["refine"]


def refine(problem, method: str = "multiple-shooting", mesh=50, guess: Optional[Guess] = None,
           tol: float = 1e-6, max_passes: int = 5, **options) -> Solution:
    """Solve, split intervals whose error exceeds `tol`, re-solve warm-started; repeat.

    The error of interval k is its relative re-simulation defect
    (``verification["interval_defects_rel"]``). Intervals above `tol` are
    halved; the next pass starts from the previous solution re-interpolated
    on the new mesh.

    Parameters
    ----------
    problem : OCP
    method : str
    mesh : Mesh or int
        Initial mesh.
    guess : Guess, optional
        Guess of the first pass.
    tol : float
        Relative defect tolerance per interval.
    max_passes : int
        Maximum number of solves.
    **options
        Transcription and solve options (see :func:`ocp.registry.split_options`).

    Returns
    -------
    Solution
        The last solution, with ``history``: one dict per pass with
        ``intervals``, ``max_error``, ``objective``, ``status``, ``iterations``.
    """
    if max_passes < 1:
        raise ValueError(f"max_passes must be >= 1, got {max_passes}")
    options["verify"] = True
    mesh = Mesh.coerce(mesh)
    history = []
    for index in range(max_passes):
        solution = solve_single(problem, method, mesh, guess, **options)
        errors = np.asarray(solution.verification["interval_defects_rel"])
        max_error = float(np.max(errors))
        history.append({"pass": index, "intervals": mesh.intervals, "max_error": max_error,
                        "objective": solution.objective, "status": solution.status,
                        "iterations": solution.stats["iterations"]})
        if not solution.success or max_error <= tol:
            break
        mesh = mesh.split(errors > tol)
        guess = from_solution(solution)
    solution.history = history
    return solution
