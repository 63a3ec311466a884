"""Mesh refinement driven by the independent re-simulation defect."""

from __future__ import annotations

from dataclasses import replace
from typing import Optional

import numpy as np

from ..guess import Guess, from_solution
from ..mesh import Mesh
from ..solution import Solution
from ..solvers.registry import SolverOptions
from ..transcriptions.registry import Discretization, solve_single

__all__ = ["refine"]


#: IPOPT options of every pass after the first: it starts from the previous pass's solution
#: interpolated onto the split mesh (no multipliers fit the new mesh), and with IPOPT's default
#: barrier (mu_init 0.1) and bound push that point is pushed off its arcs and the pass can land
#: in another local optimum. Measured on transfer-circle (5 screened optima refined, 6 passes,
#: switch refinement): with the defaults 2 of 5 ended at T = 4.91498, 2 at 4.71182, 1 at 4.70230;
#: with these, all 5 at 4.69872 ... 4.69953, each pass lower than the one before.
LOCAL = {"mu_init": 1e-4, "bound_push": 1e-8, "bound_frac": 1e-8,
         "slack_bound_push": 1e-8, "slack_bound_frac": 1e-8}


def refine(problem, mesh=50, guess: Optional[Guess] = None,
           discretization: Discretization = Discretization(), solver: SolverOptions = SolverOptions(),
           tol: float = 1e-6, max_passes: int = 5, switches: Optional[float] = None) -> Solution:
    """Solve, split intervals whose error exceeds `tol`, re-solve warm-started; repeat.

    The error of interval k is its relative re-simulation defect
    (``verification["interval_defects_rel"]``). Intervals above `tol` are
    halved; the next pass starts from the previous solution re-interpolated
    on the new mesh, with a small barrier and bound push (:data:`LOCAL`, the caller's
    ``solver.ipopt`` over it) so that it stays in the previous pass's basin. Every pass is
    verified (``solver.verify`` is forced on).

    With `switches`, the two intervals around every control jump larger than
    ``switches * (u_ub - u_lb)`` are halved too. Piecewise-constant controls can
    switch only at nodes, so an integrator with no defect still misplaces a
    bang-bang switch by up to one interval (and H jumps there); halving those
    intervals each pass moves the switches toward their continuous times. The
    passes stop when the defects are within `tol` and a pass changed the
    objective by at most ``tol * max(1, |f|)``, or after `max_passes`.

    Parameters
    ----------
    problem : OCP
    mesh : Mesh or int
        Initial mesh.
    guess : Guess, optional
        Guess of the first pass.
    discretization : Discretization
    solver : SolverOptions
    tol : float
        Relative defect tolerance per interval.
    max_passes : int
        Maximum number of solves.
    switches : float, optional
        Fraction of a control's bound range above which a jump between neighbouring
        intervals counts as a switch (e.g. 0.25); None: refine on the defect only.

    Returns
    -------
    Solution
        The last solution, with ``history``: one dict per pass with
        ``intervals``, ``max_error``, ``objective``, ``status``, ``iterations``,
        ``switches`` (intervals marked at control jumps) and ``hamiltonian_spread``.
    """
    if max_passes < 1:
        raise ValueError(f"max_passes must be >= 1, got {max_passes}")
    if switches is not None and not 0.0 < switches <= 1.0:
        raise ValueError(f"switches must be in (0, 1], got {switches}")
    solver = replace(solver, verify=True)
    mesh = Mesh.coerce(mesh)
    history = []
    for index in range(max_passes):
        solution = solve_single(problem, mesh, guess, discretization, solver)
        errors = np.asarray(solution.verification["interval_defects_rel"])
        max_error = float(np.max(errors))
        at_switch = _around_switches(problem, solution.u, switches)
        history.append({"pass": index, "intervals": mesh.intervals, "max_error": max_error,
                        "objective": solution.objective, "status": solution.status,
                        "iterations": solution.stats["iterations"],
                        "switches": int(at_switch.sum()),
                        "hamiltonian_spread": solution.hamiltonian_spread})
        split = (errors > tol) | at_switch
        settled = (index > 0 and max_error <= tol and abs(solution.objective - history[-2]["objective"])
                   <= tol * max(1.0, abs(solution.objective)))
        if not solution.success or not split.any() or settled:
            break
        mesh = mesh.split(split)
        guess = from_solution(solution)
        solver = replace(solver, ipopt={**LOCAL, **solver.ipopt})
    solution.history = history
    return solution


def _around_switches(problem, u: np.ndarray, fraction: Optional[float]) -> np.ndarray:
    """Intervals next to a jump of some control larger than `fraction` of its bound range."""
    marked = np.zeros(u.shape[0], dtype=bool)
    if fraction is None or u.shape[0] < 2:
        return marked
    span = np.asarray(problem.u_ub, float) - np.asarray(problem.u_lb, float)
    jump = np.any(np.abs(np.diff(u, axis=0)) > fraction * span, axis=1)   # never if unbounded
    marked[:-1] |= jump
    marked[1:] |= jump
    return marked
